// Conditions: lighting, shadows, occluders, blur, response, noise, bit depth,
// background clutter, photographs and textures.
#include "render_test_util.h"
#include "test_env.h"

#include "poscom/core/error.h"

#include <cstdio>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace poscom {
namespace {

using test::clean_conditions;
using test::test_camera;
using test::test_target;

Scene one_target_scene(double ratio = 0.4) {
  Scene s;
  s.cameras = {test_camera()};
  s.targets = {test_target(4, ratio, facing_pose({0, 0, 1000}, 0))};
  s.conditions = clean_conditions();
  return s;
}

Scene empty_scene(double background) {
  Scene s;
  s.cameras = {test_camera()};
  s.conditions = clean_conditions();
  s.conditions.background_reflectance = background;
  return s;
}

Eigen::Vector2d stripe0_centre(const TargetTruth &t) {
  return 0.25 * (t.vertices_px[0] + t.vertices_px[1] + t.vertices_px[2] +
                 t.vertices_px[3]);
}

template <typename T> double at(const cv::Mat &m, const Eigen::Vector2d &p) {
  return m.at<T>(int(std::lround(p.y())), int(std::lround(p.x())));
}

TEST(Noise, SameSeedSamePixelsOtherSeedOther) {
  Scene s = one_target_scene();
  s.conditions.bit_depth = 8;
  s.conditions.read_noise_dn = 2;
  s.conditions.electrons_per_dn = 4;
  s.conditions.clutter_count = 10;
  s.conditions.seed = 42;
  const cv::Mat a = render_view(s, 0).image, b = render_view(s, 0).image;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  s.conditions.seed = 43;
  const cv::Mat c = render_view(s, 0).image;
  EXPECT_GT(cv::countNonZero(a != c), 100000);
}

TEST(Noise, ReadAndShotNoiseHaveTheirSigma) {
  Scene s = empty_scene(0.5);
  s.conditions.bit_depth = 16;
  s.conditions.read_noise_dn = 40;
  cv::Mat mean, sd;
  cv::meanStdDev(render_view(s, 0).image, mean, sd);
  EXPECT_NEAR(mean.at<double>(0), 0.5 * 65535, 0.5);
  std::printf("[noise] read 40 DN: measured sd %.3f DN\n", sd.at<double>(0));
  EXPECT_NEAR(sd.at<double>(0), 40, 40 * 0.01);
  // Shot noise: variance = signal / electrons_per_dn.
  s.conditions.read_noise_dn = 0;
  s.conditions.electrons_per_dn = 2;
  cv::meanStdDev(render_view(s, 0).image, mean, sd);
  const double expect = std::sqrt(0.5 * 65535 / 2);
  EXPECT_NEAR(sd.at<double>(0), expect, expect * 0.01);
  // 8-bit read noise of 2 DN, plus quantisation (1/12 DN^2).
  s = empty_scene(0.5);
  s.conditions.bit_depth = 8;
  s.conditions.read_noise_dn = 2;
  cv::meanStdDev(render_view(s, 0).image, mean, sd);
  EXPECT_NEAR(sd.at<double>(0), std::sqrt(4 + 1.0 / 12), 0.03);
}

TEST(Response, GammaAndBlackLevelAndLinearisedRatio) {
  Scene s = one_target_scene(0.336);
  s.conditions.gamma = 0.45;
  s.conditions.black_level = 2000;
  const RenderedView v = render_view(s, 0);
  const double white = 65535, black = 2000;
  auto linearise = [&](double value) {
    return std::pow((value - black) / (white - black), 1 / 0.45);
  };
  const double stripe = at<uint16_t>(v.image, stripe0_centre(v.truth[0]));
  const double gap = at<uint16_t>(v.image, v.truth[0].center_px);
  const double bg = v.image.at<uint16_t>(3, 3);
  EXPECT_NEAR(bg, std::round(black + (white - black) * std::pow(0.35, 0.45)),
              0.5);
  EXPECT_NEAR(linearise(stripe) / linearise(gap), 0.336, 1e-4);
  // 8 bits: full scale is 255.
  s.conditions.bit_depth = 8;
  s.conditions.black_level = 10;
  const RenderedView v8 = render_view(s, 0);
  EXPECT_EQ(v8.image.type(), CV_8UC1);
  EXPECT_EQ(v8.image.at<uint8_t>(3, 3),
            std::round(10 + 245 * std::pow(0.35, 0.45)));
}

TEST(Lighting, GainAndGradientScaleLinearIntensity) {
  Scene s = empty_scene(0.5);
  s.conditions.lighting_gain = 0.8;
  s.conditions.lighting_gradient = Eigen::Vector2d(0.3, -0.1);
  const RenderedView v = render_view(s, 0);
  const double hd = std::hypot(1280, 1024) / 2, cx = 639.5, cy = 511.5;
  for (const auto &[x, y] :
       {std::pair{0, 0}, {1279, 0}, {640, 512}, {100, 900}}) {
    const double expect =
        0.5 * 0.8 * (1 + 0.3 * (x - cx) / hd - 0.1 * (y - cy) / hd);
    EXPECT_NEAR(v.linear.at<float>(y, x), expect, 1e-6) << x << "," << y;
  }
}

TEST(Lighting, ShadowMultipliesWithExactCoverage) {
  Scene s = empty_scene(0.6);
  ImagePolygon shadow;
  shadow.vertices_px = {{-10, -10}, {100.25, -10}, {100.25, 2000}, {-10, 2000}};
  shadow.factor = 0.5;
  s.conditions.shadows = {shadow};
  const RenderedView v = render_view(s, 0);
  EXPECT_NEAR(v.linear.at<float>(300, 50), 0.3, 1e-6);
  EXPECT_NEAR(v.linear.at<float>(300, 100), 0.6 * (1 - 0.75 * 0.5), 1e-6);
  EXPECT_NEAR(v.linear.at<float>(300, 101), 0.6, 1e-6);
  ImagePolygon other = shadow;
  other.view = 1; // shadows of another view do not fall here
  s.conditions.shadows = {other};
  EXPECT_NEAR(render_view(s, 0).linear.at<float>(300, 50), 0.6, 1e-6);
}

TEST(Occluder, ReplacesReflectanceOnTopOfTargets) {
  Scene s = one_target_scene();
  const auto truth = project_truth(s, 0);
  const Eigen::Vector2d c = truth[0].center_px;
  ImagePolygon strip;
  strip.vertices_px = {
      c + Eigen::Vector2d(-300, -10.5), c + Eigen::Vector2d(300, -10.5),
      c + Eigen::Vector2d(300, 10.5), c + Eigen::Vector2d(-300, 10.5)};
  strip.factor = 0.1;
  s.conditions.occluders = {strip};
  const RenderedView v = render_view(s, 0);
  EXPECT_NEAR(at<float>(v.linear, c), 0.1, 1e-6);
  EXPECT_NEAR(at<float>(v.linear, stripe0_centre(truth[0])), 0.1, 1e-6);
  EXPECT_NEAR(at<float>(v.linear, c + Eigen::Vector2d(0, 40)), 0.85, 1e-6);
}

TEST(Blur, KeepsRowIntegralsAndSoftensEdges) {
  Scene s = one_target_scene();
  const RenderedView sharp = render_view(s, 0);
  s.conditions.blur_sigma_px = 1.5;
  const RenderedView soft = render_view(s, 0);
  const cv::Rect roi(400, 300, 480, 424); // the card with background around
  double worst = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    worst = std::max(
        worst,
        std::abs(cv::sum(sharp.linear(cv::Rect(roi.x, y, roi.width, 1)))[0] -
                 cv::sum(soft.linear(cv::Rect(roi.x, y, roi.width, 1)))[0]));
  // Rows near the card's top and bottom trade intensity vertically.
  const int mid = int(sharp.truth[0].center_px.y());
  const double row_change =
      std::abs(cv::sum(sharp.linear(cv::Rect(roi.x, mid, roi.width, 1)))[0] -
               cv::sum(soft.linear(cv::Rect(roi.x, mid, roi.width, 1)))[0]);
  EXPECT_LT(row_change, 1e-3);
  EXPECT_GT(worst, 1.0);
  cv::Mat gs, gb;
  cv::Sobel(sharp.linear(roi), gs, CV_32F, 1, 0);
  cv::Sobel(soft.linear(roi), gb, CV_32F, 1, 0);
  double ms, mb;
  cv::minMaxLoc(cv::abs(gs), nullptr, &ms);
  cv::minMaxLoc(cv::abs(gb), nullptr, &mb);
  EXPECT_LT(mb, 0.5 * ms);
}

TEST(Background, ClutterIsSeededAndDrawnUnderTargets) {
  Scene s = one_target_scene();
  s.conditions.clutter_count = 40;
  const RenderedView a = render_view(s, 0), b = render_view(s, 0);
  EXPECT_EQ(cv::norm(a.linear, b.linear, cv::NORM_INF), 0.0);
  cv::Mat mean, sd;
  cv::meanStdDev(a.linear, mean, sd);
  EXPECT_GT(sd.at<double>(0), 0.1);
  // The target is on top: its interior levels are untouched.
  EXPECT_NEAR(at<float>(a.linear, a.truth[0].center_px), 0.85, 1e-6);
  EXPECT_NEAR(at<float>(a.linear, stripe0_centre(a.truth[0])), 0.34, 1e-6);
}

TEST(Background, ExplicitPolygonOfSimilarRatioNextToTarget) {
  Scene s = one_target_scene();
  const Eigen::Vector2d c = project_truth(s, 0)[0].center_px;
  // A dark bar of the stripe's reflectance on a card-white patch, beside
  // the target: a distractor with the target's ratio.
  ImagePolygon patch, bar;
  patch.vertices_px = {
      c + Eigen::Vector2d(150, -80), c + Eigen::Vector2d(300, -80),
      c + Eigen::Vector2d(300, 80), c + Eigen::Vector2d(150, 80)};
  patch.factor = 0.85;
  bar.vertices_px = {
      c + Eigen::Vector2d(200, -40), c + Eigen::Vector2d(240, -40),
      c + Eigen::Vector2d(240, 40), c + Eigen::Vector2d(200, 40)};
  bar.factor = 0.85 * 0.4;
  // Under the card, a polygon must not show.
  ImagePolygon hidden = bar;
  for (auto &p : hidden.vertices_px)
    p -= Eigen::Vector2d(220, 0);
  hidden.factor = 0.05;
  s.conditions.background_polygons = {patch, bar, hidden};
  const RenderedView v = render_view(s, 0);
  EXPECT_NEAR(at<float>(v.linear, c + Eigen::Vector2d(170, 0)), 0.85, 1e-6);
  EXPECT_NEAR(at<float>(v.linear, c + Eigen::Vector2d(220, 0)), 0.34, 1e-6);
  EXPECT_NEAR(at<float>(v.linear, c), 0.85, 1e-6);
}

TEST(Background, PhotographIsGrayReflectance) {
  const std::string path = test::photo_dir() + "/building.jpg";
  cv::Mat photo = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(photo.empty()) << path;
  Scene s = empty_scene(0.35);
  s.conditions.background_image = path;
  const RenderedView v = render_view(s, 0);
  cv::Mat resized;
  cv::resize(photo, resized, cv::Size(1280, 1024), 0, 0, cv::INTER_LINEAR);
  EXPECT_NEAR(cv::mean(v.linear)[0], cv::mean(resized)[0] / 255, 0.01);
  cv::Mat mean, sd;
  cv::meanStdDev(v.linear, mean, sd);
  EXPECT_GT(sd.at<double>(0), 0.05);
  s.conditions.background_image = "/nonexistent/photo.png";
  try {
    render_view(s, 0);
    FAIL() << "no throw";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/photo.png"),
              std::string::npos);
  }
}

/// The target drawn as a texture (0.1 mm per texel), as a generated PNG is.
cv::Mat target_texture(const RenderTarget &t, double mm_per_px) {
  const TargetGeometry &g = t.geometry;
  const double W = g.total_width_mm() + 2 * g.margin_mm;
  const double H = g.stripe_length_mm + 2 * g.margin_mm;
  cv::Mat tex(int(std::lround(H / mm_per_px)), int(std::lround(W / mm_per_px)),
              CV_8U, cv::Scalar(std::round(255 * t.card_reflectance)));
  const double px_per_mm = 1 / mm_per_px;
  for (double x0 : {-g.gap_mm / 2 - g.stripe_width_mm, g.gap_mm / 2}) {
    const int c0 = int(std::lround((x0 + W / 2) * px_per_mm));
    const int c1 =
        int(std::lround((x0 + g.stripe_width_mm + W / 2) * px_per_mm));
    const int r0 = int(std::lround(g.margin_mm * px_per_mm));
    const int r1 =
        int(std::lround((g.margin_mm + g.stripe_length_mm) * px_per_mm));
    tex(cv::Rect(c0, r0, c1 - c0, r1 - r0))
        .setTo(std::round(255 * t.card_reflectance * t.ratio));
  }
  return tex;
}

TEST(Texture, GeneratedTargetImageRendersLikeTheGeometry) {
  Scene s = one_target_scene(0.4);
  s.targets[0].T_world_target = facing_pose({40, -30, 1000}, 17, 10, 20);
  const RenderedView geo = render_view(s, 0);
  s.targets[0].texture = target_texture(s.targets[0], 0.1);
  s.targets[0].texture_mm_per_px = 0.1;
  const RenderedView tex = render_view(s, 0);
  cv::Mat diff = cv::abs(geo.linear - tex.linear);
  // Quantised texture levels (1/255) and 8x8 supersampled edges.
  double worst;
  cv::minMaxLoc(diff, nullptr, &worst);
  std::printf("[texture] |geometry - texture| mean %.3g max %.3g\n",
              cv::mean(diff)[0], worst);
  EXPECT_LT(cv::mean(diff)[0], 2e-4);
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(at<float>(tex.linear, stripe0_centre(tex.truth[0])),
              std::round(255 * 0.34) / 255, 1e-5);
}

TEST(Conditions, BadValuesThrowNamingTheField) {
  Scene s = one_target_scene();
  auto expect_throw = [&](const char *field) {
    try {
      render_view(s, 0);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
          << e.what();
    }
    s = one_target_scene();
  };
  s.conditions.bit_depth = 12;
  expect_throw("bit_depth");
  s.conditions.gamma = 0;
  expect_throw("gamma");
  s.conditions.black_level = 70000;
  expect_throw("black_level");
  s.conditions.blur_sigma_px = -1;
  expect_throw("blur_sigma_px");
  s.conditions.background_reflectance = 1.5;
  expect_throw("background_reflectance");
  s.targets[0].geometry.stripe_width_mm = 0;
  expect_throw("geometry");
}

} // namespace
} // namespace poscom
