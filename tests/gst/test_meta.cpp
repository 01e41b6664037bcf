// libgstposcom-1.0: meta API, copies, the scale transform, survival through
// queue / tee / videoconvert / videoscale, JSON and GstStructure forms.
#include "gst_fixture.h"

#include <nlohmann/json.hpp>
#include <vector>

using namespace poscom::test;
using nlohmann::json;

namespace {

GstBuffer *buffer_with_metas(int w, int h) {
  gst_setup();
  GstBuffer *buf = buffer_from_mat(cv::Mat(h, w, CV_8UC1, cv::Scalar(128)), 0);
  const std::vector<GstPoscomTarget> targets = {synthetic_target(4, 1),
                                                synthetic_target(6, 2)};
  gst_buffer_add_poscom_detection_meta(buf, GST_POSCOM_VIEW_LEFT, w, h,
                                       targets.data(), 2, 7);
  GstPoscomViewDetections left{};
  left.view = GST_POSCOM_VIEW_LEFT;
  left.width = w;
  left.height = h;
  left.n_targets = 2;
  left.targets = const_cast<GstPoscomTarget *>(targets.data());
  GstPoscomViewDetections right = left;
  right.view = GST_POSCOM_VIEW_RIGHT;
  const GstPoscomPair pairs[2] = {{0, 0}, {1, 1}};
  gst_buffer_add_poscom_stereo_meta(buf, 7, &left, &right, 0, 1000, -1000,
                                    pairs, 2, FALSE);
  GstPoscomPoseMeta *pose = gst_buffer_add_poscom_pose_meta(buf, 7, "world");
  GstPoscomPose p{};
  p.id = 4;
  p.position_mm[0] = 10, p.position_mm[1] = 20, p.position_mm[2] = 1000;
  p.rotation[0] = p.rotation[4] = p.rotation[8] = 1;
  p.rms_mm = 0.05;
  p.symmetry = "yaw-mod-180";
  gst_poscom_pose_meta_set_poses(pose, &p, 1);
  gst_poscom_pose_meta_add_reason(pose, "rms", 2);
  gst_poscom_pose_meta_add_reason(pose, "rms", 1);
  return buf;
}

void expect_scaled(const GstPoscomTarget &in, const GstPoscomTarget &out,
                   double sx, double sy) {
  for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i) {
    EXPECT_NEAR(out.vertices_px[i][0], (in.vertices_px[i][0] + 0.5) * sx - 0.5,
                1e-12);
    EXPECT_NEAR(out.vertices_px[i][1], (in.vertices_px[i][1] + 0.5) * sy - 0.5,
                1e-12);
  }
  EXPECT_NEAR(out.center_px[0], (in.center_px[0] + 0.5) * sx - 0.5, 1e-12);
}

} // namespace

TEST(Meta, AddGetAndDeepCopy) {
  GstBuffer *buf = buffer_with_metas(320, 240);
  GstPoscomDetectionMeta *d = gst_buffer_get_poscom_detection_meta(buf);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->frame, 7u);
  ASSERT_EQ(d->detections.n_targets, 2u);
  EXPECT_EQ(d->detections.targets[1].id, 6);
  GstBuffer *copy = gst_buffer_copy(buf);
  GstPoscomDetectionMeta *dc = gst_buffer_get_poscom_detection_meta(copy);
  ASSERT_NE(dc, nullptr);
  EXPECT_NE(dc->detections.targets, d->detections.targets); // deep copy
  EXPECT_EQ(0, memcmp(dc->detections.targets, d->detections.targets,
                      2 * sizeof(GstPoscomTarget)));
  GstPoscomStereoMeta *sc = gst_buffer_get_poscom_stereo_meta(copy);
  ASSERT_NE(sc, nullptr);
  EXPECT_EQ(sc->n_pairs, 2u);
  EXPECT_EQ(sc->running_time_delta, -1000);
  EXPECT_EQ(sc->views[1].view, GST_POSCOM_VIEW_RIGHT);
  GstPoscomPoseMeta *pc = gst_buffer_get_poscom_pose_meta(copy);
  ASSERT_NE(pc, nullptr);
  EXPECT_STREQ(pc->reference, "world");
  EXPECT_EQ(gst_poscom_pose_meta_get_reason(pc, "rms"), 3u);
  EXPECT_EQ(pc->n_poses, 1u);
  EXPECT_DOUBLE_EQ(pc->poses[0].position_mm[2], 1000);
  gst_buffer_unref(copy);
  gst_buffer_unref(buf);
}

TEST(Meta, ApiTags) {
  gst_setup();
  for (GType api :
       {GST_POSCOM_DETECTION_META_API_TYPE, GST_POSCOM_STEREO_META_API_TYPE}) {
    EXPECT_TRUE(gst_meta_api_type_has_tag(api, g_quark_from_string("video")));
    EXPECT_TRUE(gst_meta_api_type_has_tag(api, g_quark_from_string("size")));
    EXPECT_TRUE(
        gst_meta_api_type_has_tag(api, g_quark_from_string("orientation")));
  }
  EXPECT_FALSE(gst_meta_api_type_has_tag(GST_POSCOM_POSE_META_API_TYPE,
                                         g_quark_from_string("size")));
}

// The pixel-centre convention: x' = (x + 0.5) * s - 0.5.
TEST(Meta, ScaleTransformDirect) {
  GstBuffer *buf = buffer_with_metas(320, 240);
  GstBuffer *dst = gst_buffer_new();
  GstVideoInfo in, out;
  gst_video_info_set_format(&in, GST_VIDEO_FORMAT_GRAY8, 320, 240);
  gst_video_info_set_format(&out, GST_VIDEO_FORMAT_GRAY8, 160, 480);
  GstVideoMetaTransform t = {&in, &out};
  GstMeta *m = GST_META_CAST(gst_buffer_get_poscom_detection_meta(buf));
  ASSERT_TRUE(m->info->transform_func(
      dst, m, buf, gst_video_meta_transform_scale_get_quark(), &t));
  auto *src = gst_buffer_get_poscom_detection_meta(buf);
  auto *res = gst_buffer_get_poscom_detection_meta(dst);
  ASSERT_NE(res, nullptr);
  EXPECT_EQ(res->detections.width, 160);
  EXPECT_EQ(res->detections.height, 480);
  expect_scaled(src->detections.targets[0], res->detections.targets[0], 0.5,
                2.0);
  gst_buffer_unref(dst);
  gst_buffer_unref(buf);
}

TEST(Meta, UnknownTransformRefused) {
  GstBuffer *buf = buffer_with_metas(320, 240);
  GstBuffer *dst = gst_buffer_new();
  GstMeta *m = GST_META_CAST(gst_buffer_get_poscom_detection_meta(buf));
  EXPECT_FALSE(m->info->transform_func(dst, m, buf,
                                       g_quark_from_string("rotate"), nullptr));
  EXPECT_EQ(gst_buffer_get_poscom_detection_meta(dst), nullptr);
  gst_buffer_unref(dst);
  gst_buffer_unref(buf);
}

// Through real elements: queue, tee, a real colour conversion and a scale.
TEST(Meta, SurvivesQueueTeeVideoconvertVideoscale) {
  gst_setup();
  GstHarness *h = gst_harness_new_parse(
      "queue ! tee ! queue ! videoconvert ! video/x-raw,format=I420 ! "
      "videoscale ! capsfilter caps=video/x-raw,width=640,height=512");
  gst_harness_set_src_caps_str(h, gray_caps(1280, 1024).c_str());
  GstBuffer *in = buffer_with_metas(1280, 1024);
  GstPoscomTarget t0 =
      gst_buffer_get_poscom_detection_meta(in)->detections.targets[0];
  ASSERT_EQ(gst_harness_push(h, in), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  ASSERT_NE(out, nullptr);
  auto *d = gst_buffer_get_poscom_detection_meta(out);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->detections.width, 640);
  EXPECT_EQ(d->detections.height, 512);
  expect_scaled(t0, d->detections.targets[0], 0.5, 0.5);
  auto *s = gst_buffer_get_poscom_stereo_meta(out);
  ASSERT_NE(s, nullptr);
  expect_scaled(t0, s->views[0].targets[0], 0.5, 0.5);
  // The right view is not in a left-only picture: unchanged.
  EXPECT_DOUBLE_EQ(s->views[1].targets[0].vertices_px[0][0],
                   t0.vertices_px[0][0]);
  auto *p = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(p, nullptr);
  EXPECT_DOUBLE_EQ(p->poses[0].position_mm[2], 1000); // mm do not scale
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(Meta, JsonFollowsTheContract) {
  GstBuffer *buf = buffer_with_metas(320, 240);
  gchar *line = gst_poscom_detection_meta_to_json(
      gst_buffer_get_poscom_detection_meta(buf), 5 * GST_MSECOND);
  const json d = json::parse(line);
  g_free(line);
  EXPECT_EQ(d["schema_version"], 1);
  EXPECT_EQ(d["frame"], 7);
  EXPECT_EQ(d["pts_ns"], 5000000);
  EXPECT_TRUE(d.contains("capture_utc") && d["capture_utc"].is_null());
  EXPECT_TRUE(d.contains("source") && d["source"].is_null());
  EXPECT_EQ(d["view"], "left");
  ASSERT_EQ(d["targets"].size(), 2u);
  EXPECT_EQ(d["targets"][0]["id"], 4);
  ASSERT_EQ(d["targets"][0]["vertices_px"].size(), 8u);
  EXPECT_DOUBLE_EQ(d["targets"][0]["vertices_px"][3][0].get<double>(), 130.25);
  EXPECT_DOUBLE_EQ(d["targets"][0]["center_px"][1].get<double>(), 67.75);
  gchar *pl = gst_poscom_pose_meta_to_json(gst_buffer_get_poscom_pose_meta(buf),
                                           GST_CLOCK_TIME_NONE);
  const json p = json::parse(pl);
  g_free(pl);
  EXPECT_EQ(p["schema_version"], 1);
  EXPECT_TRUE(p["pts_ns"].is_null());
  EXPECT_TRUE(p.contains("capture_utc") && p["capture_utc"].is_null());
  EXPECT_EQ(p["reference"], "world");
  ASSERT_EQ(p["targets"].size(), 1u);
  EXPECT_EQ(p["targets"][0]["rotation"].size(), 9u);
  EXPECT_EQ(p["targets"][0]["vertices_mm"].size(), 8u);
  EXPECT_DOUBLE_EQ(p["targets"][0]["position_mm"][2].get<double>(), 1000);
  EXPECT_EQ(p["reasons"]["rms"], 3);
  gchar *sl =
      gst_poscom_stereo_meta_to_json(gst_buffer_get_poscom_stereo_meta(buf), 0);
  gchar **lines = g_strsplit(sl, "\n", -1);
  ASSERT_EQ(g_strv_length(lines), 2u);
  EXPECT_EQ(json::parse(lines[1])["view"], "right");
  g_strfreev(lines);
  g_free(sl);
  // With a capture time (ns since 1970 UTC; 2026-12-16T15:04:05.123456789Z).
  const gint64 utc_ns = 1797433445123456789LL;
  gchar *dl = gst_poscom_detection_meta_to_json_at(
      gst_buffer_get_poscom_detection_meta(buf), 0, utc_ns);
  EXPECT_EQ(json::parse(dl)["capture_utc"], "2026-12-16T15:04:05.123Z");
  g_free(dl);
  pl = gst_poscom_pose_meta_to_json_at(gst_buffer_get_poscom_pose_meta(buf), 0,
                                       utc_ns);
  // "reasons" is added after the header, which stays first.
  const auto po = nlohmann::ordered_json::parse(pl);
  EXPECT_EQ(po.begin().key(), "schema_version");
  EXPECT_EQ(po["capture_utc"], "2026-12-16T15:04:05.123Z");
  EXPECT_EQ(po["reasons"]["rms"], 3);
  g_free(pl);
  sl = gst_poscom_stereo_meta_to_json_at(gst_buffer_get_poscom_stereo_meta(buf),
                                         0, utc_ns);
  lines = g_strsplit(sl, "\n", -1);
  ASSERT_EQ(g_strv_length(lines), 2u);
  EXPECT_EQ(json::parse(lines[1])["capture_utc"], "2026-12-16T15:04:05.123Z");
  g_strfreev(lines);
  g_free(sl);
  gst_buffer_unref(buf);
}

TEST(Meta, Structures) {
  GstBuffer *buf = buffer_with_metas(320, 240);
  GstStructure *d = gst_poscom_detection_meta_to_structure(
      gst_buffer_get_poscom_detection_meta(buf));
  EXPECT_TRUE(gst_structure_has_name(d, "poscom-detections"));
  const GValue *targets = gst_structure_get_value(d, "targets");
  ASSERT_EQ(gst_value_array_get_size(targets), 2u);
  const GstStructure *t0 =
      gst_value_get_structure(gst_value_array_get_value(targets, 0));
  int id = 0;
  EXPECT_TRUE(gst_structure_get_int(t0, "id", &id));
  EXPECT_EQ(id, 4);
  const GValue *verts = gst_structure_get_value(t0, "vertices");
  ASSERT_EQ(gst_value_array_get_size(verts), 16u);
  EXPECT_DOUBLE_EQ(g_value_get_double(gst_value_array_get_value(verts, 2)),
                   110.25);
  gst_structure_free(d);
  GstStructure *p =
      gst_poscom_pose_meta_to_structure(gst_buffer_get_poscom_pose_meta(buf));
  EXPECT_STREQ(gst_structure_get_string(p, "reference"), "world");
  const GstStructure *reasons = nullptr;
  const GValue *rv = gst_structure_get_value(p, "reasons");
  ASSERT_NE(rv, nullptr);
  reasons = gst_value_get_structure(rv);
  guint rms = 0;
  EXPECT_TRUE(gst_structure_get_uint(reasons, "rms", &rms));
  EXPECT_EQ(rms, 3u);
  // Serialisable (a bus message or a log line must be able to print it).
  gchar *text = gst_structure_to_string(p);
  EXPECT_NE(strstr(text, "position-mm"), nullptr);
  g_free(text);
  gst_structure_free(p);
  GstStructure *s = gst_poscom_stereo_meta_to_structure(
      gst_buffer_get_poscom_stereo_meta(buf));
  EXPECT_EQ(gst_value_array_get_size(gst_structure_get_value(s, "pairs")), 2u);
  gst_structure_free(s);
  gst_buffer_unref(buf);
}
