// Calibration files of other tools in the elements: a pipeline given OpenCV
// stereo_calib's "intrinsics.yml,extrinsics.yml" locates as with POSCOM's
// own file; such files give no image size, so the elements take the first
// stream's and hold later frames and caps to it.
#include "locate_fixture.h"

#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_model.h"

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <opencv2/imgproc.hpp>

using namespace poscom::test;

namespace {

cv::Mat cvm(const Eigen::MatrixXd &m) {
  cv::Mat out(int(m.rows()), int(m.cols()), CV_64F);
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c)
      out.at<double>(r, c) = m(r, c);
  return out;
}

// The default cell's calibration as OpenCV's stereo_calib sample writes it
// (only the fields POSCOM reads; the sample's rectification is derived).
const std::string &sample_calibration() {
  static const std::string spec = [] {
    const auto m = poscom::load_stereo_calibration(default_calibration());
    const auto &p =
        dynamic_cast<const poscom::PinholeStereoModel &>(*m).params();
    const std::string dir = temp_dir("calibration-sample");
    cv::FileStorage fs(dir + "/intrinsics.yml", cv::FileStorage::WRITE);
    fs << "M1" << cvm(p.left.K) << "D1"
       << cvm(p.left.distortion_coefficients().transpose()) << "M2"
       << cvm(p.right.K) << "D2"
       << cvm(p.right.distortion_coefficients().transpose());
    fs.release();
    fs.open(dir + "/extrinsics.yml", cv::FileStorage::WRITE);
    fs << "R" << cvm(p.R) << "T" << cvm(p.T);
    fs.release();
    return dir + "/intrinsics.yml," + dir + "/extrinsics.yml";
  }();
  return spec;
}

guint reason_count(const GstPoscomPoseMeta *m, const char *reason) {
  guint n = 0;
  for (guint k = 0; k < m->n_reasons; ++k)
    if (strcmp(m->reasons[k].reason, reason) == 0)
      n += m->reasons[k].count;
  return n;
}

GstBuffer *sized_stereo_buffer(int w, int h, GstClockTime pts) {
  static auto l = poscom::gstbridge::to_c_targets(default_views().left);
  static auto r = poscom::gstbridge::to_c_targets(default_views().right);
  GstBuffer *buf = buffer_from_mat(default_pair().left.image, pts);
  GstPoscomViewDetections lv{GST_POSCOM_VIEW_LEFT,
                             w,
                             h,
                             guint(l.size()),
                             l.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  GstPoscomViewDetections rv{GST_POSCOM_VIEW_RIGHT,
                             w,
                             h,
                             guint(r.size()),
                             r.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  gst_buffer_add_poscom_stereo_meta(buf, 0, &lv, &rv, pts, pts, 0, nullptr, 0,
                                    FALSE);
  return buf;
}

} // namespace

TEST(CalibrationFiles, PipelineLocatesWithStereoCalibSampleFiles) {
  gst_setup();
  const auto &img = default_pair().left.image;
  // As a user writes it on a gst-launch-1.0 line: the list as one value.
  const std::string desc =
      "appsrc name=src caps=\"" + gray_caps(img.cols, img.rows) +
      "\" ! poscomlocate calibration=" + sample_calibration() +
      " ! appsink name=sink";
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  ASSERT_NE(p, nullptr) << (err ? err->message : "");
  GstElement *src = gst_bin_get_by_name(GST_BIN(p), "src");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  ASSERT_EQ(gst_element_set_state(p, GST_STATE_PLAYING),
            GST_STATE_CHANGE_ASYNC);
  ASSERT_EQ(gst_app_src_push_buffer(
                GST_APP_SRC(src),
                stereo_buffer(default_views().left, default_views().right, 0)),
            GST_FLOW_OK);
  GstSample *sample =
      gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 10 * GST_SECOND);
  ASSERT_NE(sample, nullptr) << bus_error(gst_element_get_bus(p));
  auto *m = gst_buffer_get_poscom_pose_meta(gst_sample_get_buffer(sample));
  ASSERT_NE(m, nullptr);
  const poscom::FramePoses lib =
      poscom::Locator(poscom::load_stereo_calibration(default_calibration()),
                      poscom::Catalog::thesis_default())
          .locate(default_views().left, default_views().right);
  ASSERT_GE(m->n_poses, 5u);
  ASSERT_EQ(m->n_poses, lib.targets.size());
  double worst = 0;
  for (guint k = 0; k < m->n_poses; ++k) {
    EXPECT_EQ(m->poses[k].id, lib.targets[k].id);
    for (int i = 0; i < 3; ++i)
      worst = std::max(worst, std::abs(m->poses[k].position_mm[i] -
                                       lib.targets[k].position_mm()(i)));
  }
  EXPECT_LT(worst, 1e-6);
  std::printf("[ figures  ] %u poses with %s, %.3g mm from the pinhole "
              "file's\n",
              m->n_poses, sample_calibration().c_str(), worst);
  gst_sample_unref(sample);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(p);
}

// The first frame's views give the size; a later frame of another size is
// counted as image-size-mismatch, as against a file that gives its size.
TEST(CalibrationFiles, LocateHoldsToTheFirstFrameSize) {
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomlocate", nullptr);
  g_object_set(e, "calibration", sample_calibration().c_str(), nullptr);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  const auto &img = default_pair().left.image;
  gst_harness_set_src_caps_str(h, gray_caps(img.cols, img.rows).c_str());
  const int sizes[3][2] = {
      {img.cols, img.rows}, {640, 512}, {img.cols, img.rows}};
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(gst_harness_push(h, sized_stereo_buffer(sizes[k][0], sizes[k][1],
                                                      k * GST_MSECOND)),
              GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(h);
    auto *m = gst_buffer_get_poscom_pose_meta(out);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(reason_count(m, "image-size-mismatch"), k == 1 ? 1u : 0u) << k;
    EXPECT_EQ(m->n_poses > 0, k != 1) << k;
    gst_buffer_unref(out);
  }
  gst_harness_teardown(h);
  gst_object_unref(e);
}

// poscomdetect takes the first caps' size and refuses other caps later,
// naming the files.
TEST(CalibrationFiles, DetectHoldsToTheFirstCapsSize) {
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomdetect", nullptr);
  g_object_set(e, "calibration", sample_calibration().c_str(), nullptr);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  const auto &img = default_pair().left.image;
  gst_harness_set_src_caps_str(h, gray_caps(img.cols, img.rows).c_str());
  ASSERT_EQ(gst_harness_push(h, buffer_from_mat(img, 0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_detection_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_GE(m->detections.n_targets, 5u);
  gst_buffer_unref(out);
  cv::Mat half;
  cv::resize(img, half, cv::Size(img.cols / 2, img.rows / 2));
  gst_harness_set_src_caps_str(h, gray_caps(half.cols, half.rows).c_str());
  EXPECT_NE(gst_harness_push(h, buffer_from_mat(half, GST_MSECOND)),
            GST_FLOW_OK);
  const std::string err = bus_error(bus);
  EXPECT_NE(err.find(sample_calibration()), std::string::npos) << err;
  EXPECT_NE(err.find("taken as the first stream's " + std::to_string(img.cols) +
                     "x" + std::to_string(img.rows)),
            std::string::npos)
      << err;
  gst_harness_teardown(h);
  gst_object_unref(bus);
  gst_object_unref(e);
}
