// Recall per class of real light and real lenses (recall_classes.h): what
// must hold on seeded renders, with the figures printed. Every class: no
// wrong id and no false target. bench_recall prints the same figures per id
// and the rejection reasons of the misses.
#include "recall_classes.h"
#include "test_env.h"

#include <gtest/gtest.h>
#include <limits>

namespace poscom {
namespace {

using namespace poscom::test;

struct Figures : RecallTally {
  int false_targets = 0;
  int off = 0;    // found with a vertex more than 0.5 px from the truth
  int curved = 0; // refined with their own radial term (DetectorStats)
};

// The class's frames from `seed`, detected with the frame's options, or
// with those and max_residual_sigmas unbounded, or without the targets'
// radial term.
Figures run(const std::string &name, int frames, uint64_t seed = 14,
            bool residual_test = true, bool radial_term = true) {
  const RecallClass cls = recall_class(name);
  EXPECT_FALSE(cls.name.empty()) << name;
  Figures f;
  std::mt19937_64 rng(seed);
  for (int i = 0; i < frames && cls.make; ++i) {
    RecallFrame rf = cls.make(rng);
    if (!residual_test)
      rf.options.max_residual_sigmas = std::numeric_limits<double>::infinity();
    rf.options.target_radial_term = radial_term;
    const RenderedView v = render_view(rf.scene, 0);
    DetectorStats st;
    const ViewDetections d =
        Detector(Catalog::thesis_default(), rf.options).detect(v.image, &st);
    f.curved += st.curved_targets;
    for (const TargetTruth &t : v.truth)
      if (t.in_view && t.facing) {
        const TruthMatch m = match_truth(t, d);
        f.add(t, m);
        f.off += m.found && m.id == t.id && m.max_error_px > 0.5;
      }
    f.false_targets += unmatched_detections(v.truth, d);
  }
  printf("%-13s %d/%d found (%.2f %%), wrong %d, false %d, vertex RMS %.4f px, "
         "bias %+.4f px, %d off by > 0.5 px, %d curved\n",
         name.c_str(), f.found, f.total, 100 * f.recall(), f.wrong,
         f.false_targets, f.rms(), f.bias(), f.off, f.curved);
  EXPECT_EQ(f.wrong, 0) << name;
  EXPECT_EQ(f.false_targets, 0) << name;
  return f;
}

// 40 frames (280 targets) per class in the release build, a quarter of
// that under the sanitizers; the seeds are fixed, so the figures repeat.
int frames() { return kInstrumentedDivisor > 1 ? 10 : 40; }

// Noise 1 DN, blur 0.6 px: vertex RMS 0.0087 px with the edge model fit
// (0.0157 px from the edge points alone), the Cramer-Rao bound 0.005 px
// (bench_crb); 0.0094 px in the first 10 frames (the sanitizer build's).
// The radial term taken as measured on straight targets made it 0.0104.
TEST(Recall, PlainConditions) {
  const Figures f = run("plain", frames());
  EXPECT_GE(f.recall(), 0.995);
  EXPECT_LT(f.rms(), kInstrumentedDivisor > 1 ? 0.011 : 0.0095);
  // Straight edges are refitted curved only where noise passes the gate
  // and the bend floor: 3 of 280.
  EXPECT_LE(f.curved, f.found / 20);
  EXPECT_LT(std::abs(f.bias()), 0.003);
}

// The thesis's own camera close up: stripes 80-110 px wide, edges curved
// by k1 -0.2, no intrinsics given. The affine prediction of the other
// stripe from one stripe missed it by 4-5 px under 17 deg of yaw (9 of 20
// lost); the stripe's homography carries the perspective. Vertex RMS
// 0.0108 px with each target's radial term, 0.044 px with straight lines.
TEST(Recall, LargeCloseTargets) {
  const Figures f = run("close", frames());
  EXPECT_GE(f.recall(), 0.995);
  EXPECT_LT(f.rms(), 0.015);
  EXPECT_GE(f.curved, f.found * 9 / 10); // 40 of 40
}

// Gamma 0.45 and read noise 3 DN: the palest target (ratio 0.82) has a
// 0.14 step in 0.023 of noise, and a fixed flatness floor rejected every
// seed of it (0 of 40); the coarse search now scales with the frame's noise.
// 279/280 (1116/1120 over seeds 14-17): a target whose outer sides and two
// ends closed a false quadrilateral is found from its stripes' long sides.
TEST(Recall, LowContrastWithNoise) {
  const Figures f = run("low-contrast", frames());
  EXPECT_GE(f.recall(), kInstrumentedDivisor > 1 ? 0.98 : 0.995);
}

// k1 to +-0.25 and no intrinsics: straight lines fitted to curved edges
// left 0.036 px; each target's own radial term (radial_term.h) takes the
// curvature out: 0.0146 px over 40 frames, 0.0161 px with the principal
// point up to 40 px off the centre the term assumes (0.0386 straight).
TEST(Recall, StrongDistortionWithoutIntrinsics) {
  for (const char *name : {"distorted", "off-centre"}) {
    const Figures f = run(name, frames());
    const Figures straight = run(name, frames(), 14, true, false);
    EXPECT_GE(f.recall(), 0.995) << name;
    EXPECT_LT(f.rms(), 0.018) << name;
    EXPECT_GT(straight.rms(), 2 * f.rms()) << name;
    // 168 and 186 of 280 bend by more than the 0.01 px floor.
    EXPECT_GE(f.curved, f.found / 2) << name;
    EXPECT_EQ(straight.curved, 0) << name;
  }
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
// frame: 265/280 (94.6 %); 64/70 in the sanitizer build's 10 frames (its
// clang build without the AVX2 paths flips a few marginal targets). 1027
// of 1120 over seeds 14-17 (991 before shadowed pairs were left out of the
// photometric agreement). Still short of the goal (99.5 %): a shadow
// boundary parallel to an edge and within the fine search's reach of it
// (4 px) spoils that edge's profiles, and when it runs along the gap both
// stripes' inner sides go unfound.
TEST(Recall, ShadowStrips) {
  const Figures f = run("shadows", frames());
  EXPECT_GE(f.recall(), kInstrumentedDivisor > 1 ? 0.9 : 0.93);
}

// A shadow boundary beside an edge bends its fitted line; the homography
// residual then exceeds what the image noise explains, and the target is
// rejected instead of reported off. Seed 15, 40 frames in both builds (the
// few bent targets need them): found targets off by more than 0.5 px, 0
// against 5 without the test (up to 4.1 px off; vertex RMS 0.021 against
// 0.154 px); in the sanitizer build 1 against 3 (RMS 0.030 against 0.049
// px). A moved short line is a perspective change a homography absorbs:
// no residual shows it.
TEST(Recall, ShadowBentEdgesAreNotReported) {
  const Figures with = run("shadows", 40, 15);
  const Figures without = run("shadows", 40, 15, false);
  EXPECT_LE(with.off, 1);
  EXPECT_GE(without.off, with.off + 2);
  EXPECT_LT(with.rms(), 0.04);
}

} // namespace
} // namespace poscom
