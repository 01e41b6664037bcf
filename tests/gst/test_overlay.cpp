// poscomoverlay: draws where the metas say, in gray and colour formats,
// leaves frames without metas alone, projects pose axes with a calibration.
#include "gst_fixture.h"

#include "gst/poscom/poscom-bridge.h"
#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"
#include "poscom/stereo/locator.h"

using namespace poscom::test;

namespace {

guint8 pixel(GstBuffer *b, int stride, int bpp, int x, int y, int c = 0) {
  GstMapInfo map;
  gst_buffer_map(b, &map, GST_MAP_READ);
  const guint8 v = map.data[y * stride + x * bpp + c];
  gst_buffer_unmap(b, &map);
  return v;
}

GstBuffer *flat(int w, int h, int bpp, guint8 value) {
  GstBuffer *b = gst_buffer_new_allocate(nullptr, size_t(w) * h * bpp, nullptr);
  gst_buffer_memset(b, 0, value, size_t(w) * h * bpp);
  GST_BUFFER_PTS(b) = 0;
  return b;
}

} // namespace

TEST(Overlay, DrawsVerticesInGrayAndColour) {
  gst_setup();
  const GstPoscomTarget t = synthetic_target(4, 1);
  for (const char *format : {"GRAY8", "BGRx"}) {
    const int bpp = std::string(format) == "GRAY8" ? 1 : 4;
    GstHarness *h = gst_harness_new("poscomoverlay");
    gst_harness_set_src_caps_str(h, gray_caps(320, 240, format).c_str());
    GstBuffer *in = flat(320, 240, bpp, 0);
    gst_buffer_add_poscom_detection_meta(in, GST_POSCOM_VIEW_LEFT, 320, 240, &t,
                                         1, 0);
    ASSERT_EQ(gst_harness_push(h, in), GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(h);
    const int vx = int(std::lround(t.vertices_px[0][0]));
    const int vy = int(std::lround(t.vertices_px[0][1]));
    EXPECT_GT(pixel(out, 320 * bpp, bpp, vx, vy, bpp == 4 ? 2 : 0), 100)
        << format << ": vertex 0 drawn";
    EXPECT_EQ(pixel(out, 320 * bpp, bpp, 300, 230), 0) << "far corner clean";
    EXPECT_NE(gst_buffer_get_poscom_detection_meta(out), nullptr);
    gst_buffer_unref(out);
    // No meta: nothing drawn.
    ASSERT_EQ(gst_harness_push(h, flat(320, 240, bpp, 0)), GST_FLOW_OK);
    out = gst_harness_pull(h);
    EXPECT_EQ(pixel(out, 320 * bpp, bpp, vx, vy), 0);
    gst_buffer_unref(out);
    gst_harness_teardown(h);
  }
}

// A real frame, its stereo meta and poses: axes projected for every pose.
TEST(Overlay, ProjectsPoseAxesWithCalibration) {
  gst_setup();
  const auto &pair = default_pair();
  const poscom::Detector det(poscom::Catalog::thesis_default());
  const auto l = det.detect(pair.left.image), r = det.detect(pair.right.image);
  const poscom::Locator loc(
      poscom::load_stereo_calibration(default_calibration()),
      poscom::Catalog::thesis_default());
  const poscom::FramePoses poses = loc.locate(l, r);
  ASSERT_FALSE(poses.targets.empty());
  GstBuffer *buf = buffer_from_mat(pair.left.image, 0);
  auto lc = poscom::gstbridge::to_c_targets(l);
  auto rc = poscom::gstbridge::to_c_targets(r);
  const int w = pair.left.image.cols, h = pair.left.image.rows;
  GstPoscomViewDetections lv{GST_POSCOM_VIEW_LEFT,
                             w,
                             h,
                             guint(lc.size()),
                             lc.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  GstPoscomViewDetections rv{GST_POSCOM_VIEW_RIGHT,
                             w,
                             h,
                             guint(rc.size()),
                             rc.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  gst_buffer_add_poscom_stereo_meta(buf, 0, &lv, &rv, 0, 0, 0, nullptr, 0,
                                    FALSE);
  GstPoscomPoseMeta *pm =
      gst_buffer_add_poscom_pose_meta(buf, 0, poses.reference.c_str());
  const auto pc = poscom::gstbridge::to_c_poses(poses);
  gst_poscom_pose_meta_set_poses(pm, pc.data(), guint(pc.size()));
  if (poses.T_world_left) {
    gdouble pos[3], rot[9];
    poscom::gstbridge::isometry_to_c(*poses.T_world_left, pos, rot);
    gst_poscom_pose_meta_set_rig_pose(pm, pos, rot);
  }
  GstElement *e = gst_element_factory_make("poscomoverlay", nullptr);
  g_object_set(e, "calibration", default_calibration().c_str(), nullptr);
  GstHarness *hh = gst_harness_new_with_element(e, "sink", "src");
  gst_harness_set_src_caps_str(hh, gray_caps(w, h).c_str());
  ASSERT_EQ(gst_harness_push(hh, buf), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(hh);
  ASSERT_NE(out, nullptr);
  guint64 drawn = 0, targets = 0;
  g_object_get(e, "poses-drawn", &drawn, "targets-drawn", &targets, nullptr);
  EXPECT_EQ(targets, l.targets.size());
  EXPECT_EQ(drawn, poses.targets.size());
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
  gst_object_unref(e);
}
