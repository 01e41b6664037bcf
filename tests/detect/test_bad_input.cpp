// Bad input gives a clear error or an empty result, never a crash; the
// camera response and 16-bit input are honoured.
#include "detect_scenes.h"
#include "poscom/core/error.h"

#include <gtest/gtest.h>

namespace poscom {
namespace {

using namespace poscom::test;

void expect_error(const cv::Mat &img, const std::string &part) {
  const Detector det(Catalog::thesis_default());
  try {
    det.detect(img);
    ADD_FAILURE() << "no error for " << part;
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(BadInput, ErrorsForUnusableImages) {
  expect_error(cv::Mat(), "image: is empty");
  expect_error(cv::Mat(64, 64, CV_32FC1, cv::Scalar(0.5)), "unsupported type");
  expect_error(cv::Mat(64, 64, CV_8UC3, cv::Scalar(9, 9, 9)),
               "unsupported type");
}

TEST(BadInput, EmptyResultForImagesWithoutContent) {
  const Detector det(Catalog::thesis_default());
  const cv::Mat tiny(1, 1, CV_8UC1, cv::Scalar(128));
  const cv::Mat black(1024, 1280, CV_8UC1, cv::Scalar(0));
  const cv::Mat saturated(1024, 1280, CV_8UC1, cv::Scalar(255));
  const cv::Mat black16(480, 640, CV_16UC1, cv::Scalar(0));
  for (const cv::Mat *m : {&tiny, &black, &saturated, &black16}) {
    DetectorStats st;
    const ViewDetections d = det.detect(*m, &st);
    EXPECT_TRUE(d.targets.empty());
    EXPECT_EQ(d.image_width, m->cols);
    EXPECT_EQ(st.seeds, 0);
  }
  const cv::Mat thin(3, 2000, CV_8UC1, cv::Scalar(200));
  EXPECT_TRUE(det.detect(thin).targets.empty());
}

TEST(BadInput, OptionErrorsNameTheField) {
  DetectorOptions o;
  o.response.gamma = 0;
  EXPECT_THROW(Detector(Catalog::thesis_default(), o), Error);
  o = DetectorOptions{};
  o.response.black_level_dn = 100;
  o.response.white_level_dn = 50;
  try {
    Detector d(Catalog::thesis_default(), o);
    ADD_FAILURE();
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("white_level_dn"), std::string::npos);
  }
  o = DetectorOptions{};
  o.scan_spacing_px = 0;
  EXPECT_THROW(Detector(Catalog::thesis_default(), o), Error);
  EXPECT_THROW(Detector(Catalog{}), Error);
}

// A light-on-dark entry would never be found (the detector looks for dark
// stripes): refused, naming the target, instead of silently missing.
TEST(BadInput, LightOnDarkCatalogIsRefused) {
  std::vector<CatalogEntry> entries = Catalog::thesis_default().entries();
  entries[2].polarity = Polarity::kLightOnDark;
  const Catalog c(entries, "test");
  try {
    Detector d(c);
    ADD_FAILURE() << "no error for a light-on-dark catalog";
  } catch (const Error &e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("target " + std::to_string(entries[2].id)),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("light-on-dark"), std::string::npos) << what;
  }
}

Scene response_scene(uint64_t seed) {
  std::mt19937_64 rng(seed);
  Scene s = random_seven(test_camera(false), rng, 30, 1000, 1200);
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 1.0;
  s.conditions.seed = seed;
  return s;
}

int correct_ids(const Detector &det, const RenderedView &v) {
  const ViewDetections d = det.detect(v.image);
  int ok = 0;
  for (const auto &t : v.truth) {
    const TruthMatch m = match_truth(t, d);
    ok += t.in_view && m.found && m.id == t.id && m.max_error_px < 0.3;
  }
  EXPECT_EQ(unmatched_detections(v.truth, d), 0);
  return ok;
}

TEST(CameraResponse, GammaAndBlackLevelAreLinearised) {
  Scene s = response_scene(31);
  s.conditions.gamma = 0.45;
  s.conditions.black_level = 16;
  const RenderedView v = render_view(s, 0);
  DetectorOptions o;
  o.response.gamma = 0.45;
  o.response.black_level_dn = 16;
  EXPECT_EQ(correct_ids(Detector(Catalog::thesis_default(), o), v), 7);
}

TEST(CameraResponse, SixteenBitAndTwelveBitData) {
  Scene s = response_scene(32);
  s.conditions.bit_depth = 16;
  const RenderedView v = render_view(s, 0);
  ASSERT_EQ(v.image.type(), CV_16UC1);
  EXPECT_EQ(correct_ids(Detector(Catalog::thesis_default()), v), 7);
  // The same data as 12-bit values in 16-bit words.
  RenderedView v12 = v;
  v.image.convertTo(v12.image, CV_16U, 4095.0 / 65535.0);
  DetectorOptions o;
  o.response.white_level_dn = 4095;
  EXPECT_EQ(correct_ids(Detector(Catalog::thesis_default(), o), v12), 7);
}

TEST(CameraResponse, RoiWithStrideIsNotCopied) {
  const RenderedView v = render_view(response_scene(33), 0);
  cv::Mat big(v.image.rows + 40, v.image.cols + 64, CV_8UC1, cv::Scalar(90));
  v.image.copyTo(big(cv::Rect(32, 20, v.image.cols, v.image.rows)));
  const cv::Mat roi = big(cv::Rect(32, 20, v.image.cols, v.image.rows));
  ASSERT_FALSE(roi.isContinuous());
  RenderedView wrapped;
  wrapped.image = roi;
  wrapped.truth = v.truth;
  EXPECT_EQ(correct_ids(Detector(Catalog::thesis_default()), wrapped), 7);
}

// Blinds, grilles, printed patterns: every edge is a plausible stripe side.
// The work bounds end the frame (the result is empty, not wrong) instead of
// the 29 s one such 640x480 frame took without them. Bands 10 px wide: the
// seeds ask for a bright side flat over 6 px, which 6 px bands are not.
TEST(BadInput, StripeTextureIsBoundedByTheWorkLimits) {
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(1280, 1024)}) {
    cv::Mat m(size, CV_8UC1);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        m.at<uchar>(y, x) = ((x / 10 + y / 40) % 2) ? 230 : 20;
    const Detector det(Catalog::thesis_default());
    DetectorStats st;
    const ViewDetections d = det.detect(m, &st);
    printf("stripe texture %dx%d: %zu targets, %.1f ms, %d segments, %d "
           "stripes, %d hypotheses, graph truncated %d, hypotheses "
           "truncated %d\n",
           size.width, size.height, d.targets.size(), st.total_ms, st.segments,
           st.stripe_candidates, st.hypotheses, st.graph_truncated,
           st.hypotheses_truncated);
    EXPECT_TRUE(d.targets.empty());
    EXPECT_TRUE(st.graph_truncated);
    EXPECT_LE(st.hypotheses, det.options().max_hypotheses);
  }
}

} // namespace
} // namespace poscom
