// Recall per class of real light and real lenses (recall_classes.h): what
// must hold on seeded renders, with the figures printed. Every class: no
// wrong id and no false target. bench_recall prints the same figures per id
// and the rejection reasons of the misses.
#include "recall_classes.h"
#include "test_env.h"

#include <gtest/gtest.h>

namespace poscom {
namespace {

using namespace poscom::test;

struct Figures : RecallTally {
  int false_targets = 0;
};

Figures run(const std::string &name, int frames) {
  const RecallClass cls = recall_class(name);
  EXPECT_FALSE(cls.name.empty()) << name;
  Figures f;
  std::mt19937_64 rng(14);
  for (int i = 0; i < frames && cls.make; ++i) {
    const RecallFrame rf = cls.make(rng);
    const RenderedView v = render_view(rf.scene, 0);
    const ViewDetections d =
        Detector(Catalog::thesis_default(), rf.options).detect(v.image);
    for (const TargetTruth &t : v.truth)
      if (t.in_view && t.facing)
        f.add(t, match_truth(t, d));
    f.false_targets += unmatched_detections(v.truth, d);
  }
  printf("%-13s %d/%d found (%.2f %%), wrong %d, false %d, vertex RMS %.4f px, "
         "bias %+.4f px\n",
         name.c_str(), f.found, f.total, 100 * f.recall(), f.wrong,
         f.false_targets, f.rms(), f.bias());
  EXPECT_EQ(f.wrong, 0) << name;
  EXPECT_EQ(f.false_targets, 0) << name;
  return f;
}

// 40 frames (280 targets) per class in the release build, a quarter of
// that under the sanitizers; the seeds are fixed, so the figures repeat.
int frames() { return kInstrumentedDivisor > 1 ? 10 : 40; }

// Noise 1 DN, blur 0.6 px: vertex RMS 0.0085 px with the edge model fit
// (0.0157 px from the edge points alone), the Cramer-Rao bound 0.005 px
// (bench_crb).
TEST(Recall, PlainConditions) {
  const Figures f = run("plain", frames());
  EXPECT_GE(f.recall(), 0.995);
  EXPECT_LT(f.rms(), 0.015);
  EXPECT_LT(std::abs(f.bias()), 0.003);
}

// The thesis's own camera close up: stripes 80-110 px wide, edges curved
// by k1 -0.2, no intrinsics given. The affine prediction of the other
// stripe from one stripe missed it by 4-5 px under 17 deg of yaw (9 of 20
// lost); the stripe's homography carries the perspective.
TEST(Recall, LargeCloseTargets) {
  const Figures f = run("close", frames());
  EXPECT_GE(f.recall(), 0.995);
  EXPECT_LT(f.rms(), 0.06);
}

// Gamma 0.45 and read noise 3 DN: the palest target (ratio 0.82) has a
// 0.14 step in 0.023 of noise, and a fixed flatness floor rejected every
// seed of it (0 of 40); the coarse search now scales with the frame's noise.
TEST(Recall, LowContrastWithNoise) {
  const Figures f = run("low-contrast", frames());
  EXPECT_GE(f.recall(), 0.98);
}

TEST(Recall, StrongDistortionWithoutIntrinsics) {
  const Figures f = run("distorted", frames());
  EXPECT_GE(f.recall(), 0.995);
  EXPECT_LT(f.rms(), 0.05);
}

TEST(Recall, SteepTilt) {
  const Figures f = run("tilt", frames());
  EXPECT_GE(f.recall(), 0.98);
}

TEST(Recall, DimLightWithGradients) {
  const Figures f = run("gain", frames());
  EXPECT_GE(f.recall(), 0.995);
}

// Stripes 8 to 256 px wide: the span of the target graph follows the image
// size, and the short lines of the smallest targets rest on profiles along
// their normal (no profile along an image axis clears the long edges).
// 117/118 found (117/120 and 119/120 on seeds 15 and 16); the misses are
// stripes 7.5-8.8 px wide and one of 11.6 px.
TEST(Recall, StripeWidths) {
  // One target per frame: 120 frames in both builds, so that the floor
  // sits five targets below the measured recall, not one.
  const Figures f = run("stripe-width", 120);
  EXPECT_GE(f.recall(), 0.95);
}

// Half-light strips across the cards, one along the gap, up to three per
// frame: 254/280 (90.7 %; 249 before the quick check tried each side
// against the card across it), 64/70 in the sanitizer build's 10 frames.
// Still short of the goal (99.5 %): two strips crossing over a pale
// target (ids 10, 12: a shadowed gap is darker than a lit stripe) fail
// the photometric checks, and a strip along the gap that also covers the
// stripes' inner sides leaves those sides unfound or of reversed polarity.
TEST(Recall, ShadowStrips) {
  const Figures f = run("shadows", frames());
  EXPECT_GE(f.recall(), 0.89);
}

} // namespace
} // namespace poscom
