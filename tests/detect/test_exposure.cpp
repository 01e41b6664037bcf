// Exposure the detector cannot use, reported instead of silent: targets
// whose white card clips (too much exposure or gain) are found by their
// shape, counted and never named; dim targets are counted.
#include "detect_scenes.h"

#include "poscom/detect/auto_response.h"

#include <cstdio>
#include <gtest/gtest.h>

using namespace poscom;
using namespace poscom::test;

namespace {

Scene lit_scene(uint64_t seed, double gain) {
  std::mt19937_64 rng(seed);
  Scene s = random_seven(test_camera(false), rng, 30, 1000, 1300);
  s.conditions.lighting_gain = gain;
  s.conditions.blur_sigma_px = 0.6;
  s.conditions.read_noise_dn = 1.0;
  s.conditions.seed = seed;
  return s;
}

} // namespace

// Gain 1.2: every card clips (0.85 x 1.2 > 1), no stripe does. The targets
// are still found by their shape, reported as saturated, and none is named.
// Gain 1.5 clips the light stripes too (id 14 entirely): fewer are found
// (24 of 42), none is named. The user must be told there too, so at least
// half are reported.
TEST(Exposure, SaturatedCardsAreReportedNotNamed) {
  for (double gain : {1.2, 1.5}) {
    const Detector det(Catalog::thesis_default());
    int saturated = 0, named = 0, in_view = 0;
    for (int k = 0; k < 6; ++k) {
      const RenderedView v = render_view(lit_scene(10 + k, gain), 0);
      DetectorStats st;
      const ViewDetections d = det.detect(v.image, &st);
      for (const auto &t : v.truth)
        in_view += t.in_view;
      saturated += st.saturated_targets;
      named += static_cast<int>(d.targets.size());
      EXPECT_EQ(st.saturated_targets, static_cast<int>(d.saturated.size()));
      EXPECT_EQ(st.rejected(DetectorRejection::kSaturated),
                st.saturated_targets);
      for (const auto &s : d.saturated) {
        EXPECT_EQ(s.id, -1);
        bool on_truth = false;
        for (const auto &t : v.truth)
          on_truth = on_truth || (s.center_px - t.center_px).norm() < 10;
        EXPECT_TRUE(on_truth); // a real target, not texture
      }
    }
    std::printf("gain %.1f: %d of %d targets reported saturated, %d named\n",
                gain, saturated, in_view, named);
    EXPECT_EQ(named, 0);
    EXPECT_GE(saturated, (gain < 1.3 ? 0.9 : 0.5) * in_view) << "gain " << gain;
  }
}

// The same under response=auto: a saturated frame fixes no response.
TEST(Exposure, SaturatedFramesFixNoResponse) {
  AutoResponseDetector det(Catalog::thesis_default(), DetectorOptions{});
  for (int k = 0; k < 3; ++k) {
    const RenderedView v = render_view(lit_scene(20 + k, 1.5), 0);
    DetectorStats st;
    const ViewDetections d = det.detect(v.image, &st);
    EXPECT_TRUE(d.targets.empty());
    EXPECT_GT(st.saturated_targets, 0);
  }
  EXPECT_FALSE(det.tracker().established());
}

// A well exposed frame has nothing saturated and nothing dim; at gain 0.06
// the cards are dim (linear 0.05) and counted.
TEST(Exposure, DimTargetsAreCounted) {
  const Detector det(Catalog::thesis_default());
  DetectorStats st;
  det.detect(render_view(lit_scene(30, 0.9), 0).image, &st);
  EXPECT_EQ(st.saturated_targets, 0);
  EXPECT_EQ(st.dim_targets, 0);
  det.detect(render_view(lit_scene(30, 0.06), 0).image, &st);
  std::printf("gain 0.06: %d found, %d dim\n", st.targets, st.dim_targets);
  EXPECT_GT(st.dim_targets, 0);
}
