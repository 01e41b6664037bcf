// Brightness probes and the seed / rectangle locator on rendered targets.
#include "poscom/core/error.h"
#include "poscom/render/scene.h"
#include "poscom/train/brightness_probe.h"
#include "poscom/train/seed_locate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace poscom;

namespace {

RenderConditions conditions(double gain, uint64_t seed) {
  RenderConditions c;
  c.lighting_gain = gain;
  c.lighting_gradient = {0.2, -0.1};
  c.electrons_per_dn = 30;
  c.read_noise_dn = 0.8;
  c.blur_sigma_px = 0.7;
  c.supersampling = 4;
  c.seed = seed;
  return c;
}

double mean_ratio(const std::vector<BrightnessProbe> &p) {
  double s = 0;
  for (const auto &x : p)
    s += x.ratio;
  return s / p.size();
}

} // namespace

TEST(BrightnessProbe, RatiosOfRenderedTargetsFromTrueVertices) {
  Scene scene = make_default_cell();
  scene.conditions = conditions(0.9, 5);
  const RenderedView view = render_view(scene, 0);
  for (const auto &truth : view.truth) {
    ASSERT_TRUE(truth.in_view) << truth.id;
    ProbeStats st;
    const auto probes = probe_target(view.image, truth.vertices_px, {}, &st);
    EXPECT_EQ(st.requested, 32);
    EXPECT_EQ(st.valid, 32) << "target " << truth.id;
    double ratio = 0;
    for (const auto &t : scene.targets)
      if (t.id == truth.id)
        ratio = t.ratio;
    EXPECT_NEAR(mean_ratio(probes), ratio, 0.004) << "target " << truth.id;
    for (const auto &p : probes) {
      EXPECT_GT(p.gradient, 10.0);
      EXPECT_LT(p.max_brightness, 255.0);
    }
  }
}

TEST(BrightnessProbe, LinearisesAGammaCamera) {
  Scene scene = make_default_cell();
  scene.conditions = conditions(0.8, 6);
  scene.conditions.gamma = 0.45;
  const RenderedView view = render_view(scene, 1);
  ProbeOptions linear, gamma;
  gamma.response.gamma = 0.45;
  const auto &truth = view.truth[2];
  const double ratio = scene.targets[2].ratio;
  ASSERT_EQ(scene.targets[2].id, truth.id);
  const double raw =
      mean_ratio(probe_target(view.image, truth.vertices_px, linear));
  const double lin =
      mean_ratio(probe_target(view.image, truth.vertices_px, gamma));
  EXPECT_NEAR(lin, ratio, 0.006);
  EXPECT_NEAR(raw, std::pow(ratio, 0.45), 0.01); // what the thesis saw in
                                                 // gamma 0.45 mode
}

TEST(SeedLocate, SeedAndRectFindTheVertices) {
  Scene scene = make_default_cell();
  scene.conditions = conditions(0.9, 7);
  const RenderedView view = render_view(scene, 0);
  for (const auto &truth : view.truth) {
    // Seed: the centre of stripe 0; rect: around the card.
    const Eigen::Vector2d seed =
        (truth.vertices_px[0] + truth.vertices_px[2]) / 2;
    const TargetVertices v = locate_target_at_seed(view.image, seed, {});
    Eigen::Vector2d lo = truth.vertices_px[0], hi = lo;
    for (const auto &p : truth.vertices_px)
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const cv::Rect rect(int(lo.x()) - 12, int(lo.y()) - 12,
                        int(hi.x() - lo.x()) + 24, int(hi.y() - lo.y()) + 24);
    const TargetVertices w = locate_target_in_rect(view.image, rect, {});
    // Either labelling of the half turn is the same target.
    for (const TargetVertices *found : {&v, &w}) {
      double direct = 0, turned = 0;
      for (int k = 0; k < 8; ++k) {
        direct = std::max(direct, ((*found)[k] - truth.vertices_px[k]).norm());
        turned = std::max(turned, ((*found)[TargetGeometry::kHalfTurn[k]] -
                                   truth.vertices_px[k])
                                      .norm());
      }
      EXPECT_LT(std::min(direct, turned), 1.0) << "target " << truth.id;
    }
  }
}

TEST(SeedLocate, BadSeedsAndRectsSayWhy) {
  Scene scene = make_default_cell();
  scene.conditions = conditions(0.9, 8);
  const RenderedView view = render_view(scene, 0);
  // Between two cards: background, no stripe.
  try {
    locate_target_at_seed(view.image, {640, 40}, {});
    FAIL();
  } catch (const Error &e) {
    EXPECT_EQ(std::string(e.what()).rfind("seed (640.0, 40.0): ", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(locate_target_at_seed(view.image, {5000, 10}, {}), Error);
  // A gray ramp holds no target.
  cv::Mat ramp(200, 200, CV_8UC1);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x)
      ramp.at<uchar>(y, x) = static_cast<uchar>(40 + x / 2);
  try {
    locate_target_in_rect(ramp, {10, 10, 150, 150}, {});
    FAIL();
  } catch (const Error &e) {
    EXPECT_EQ(std::string(e.what()).rfind("rect 10,10,150,150: ", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(locate_target_in_rect(ramp, {150, 150, 100, 100}, {}), Error);
}

#include "gray_chart.h"
#include "poscom/train/gray_step_response.h"

TEST(GrayStepResponse, RecoversGammaAndBlackFromAChart) {
  // The printed chart, seen by a gamma 0.45 camera with a 9 DN black level
  // and 1 DN of noise: v = 9 + 230 * reflectance^0.45.
  const test::SeenChart c = test::seen_gray_chart(0.45, 9, 230, 1.0, 3);
  const cv::Mat &seen = c.image;
  const cv::Rect &rect = c.steps;
  const std::vector<double> &grays = c.grays;
  const PrinterResponse printer = PrinterResponse::thesis_default();
  const auto values = measure_gray_steps(seen, rect, 9);
  std::vector<double> rho;
  for (double g : grays)
    rho.push_back(printer.ratio_for_gray(g));
  const GrayStepFit fit = fit_gray_steps(rho, values);
  std::printf("gray steps: gamma %.4f black %.2f white %.2f rms %.3f DN\n",
              fit.response.gamma, fit.response.black_level_dn,
              fit.response.white_level_dn, fit.rms_dn);
  EXPECT_NEAR(fit.response.gamma, 0.45, 0.02);
  EXPECT_NEAR(fit.response.black_level_dn, 9.0, 2.0);
  EXPECT_NEAR(fit.response.white_level_dn, 239.0, 2.0);
  EXPECT_LT(fit.rms_dn, 0.6);
  EXPECT_THROW(fit_gray_steps({0.5, 0.6}, {10, 20}), Error);
  EXPECT_THROW(measure_gray_steps(seen, {0, 0, 5000, 10}, 9), Error);
}
