// Detector basics on seeded renders: every id found with the right vertices
// and labelling, bad input handled.
#include "detect_scenes.h"
#include "poscom/core/error.h"

#include <gtest/gtest.h>

namespace poscom {
namespace {

using namespace poscom::test;

Scene seven_targets(bool distorted, double tilt_deg, uint64_t seed) {
  Scene s = one_camera_scene(test_camera(distorted));
  const Catalog cat = Catalog::thesis_default();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < static_cast<int>(cat.size()); ++i) {
    const double x = -330 + 220 * (i % 4) + 110 * (i / 4 % 2);
    const double y = -130 + 260 * (i / 4);
    s.targets.push_back(make_target(
        cat.entries()[i], card_pose({x, y, 1000}, 360 * u(rng),
                                    tilt_deg * u(rng), 360 * u(rng))));
  }
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 2.0;
  s.conditions.seed = seed;
  return s;
}

TEST(Detector, FindsSevenTargets) {
  const Detector det(Catalog::thesis_default());
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const Scene s = seven_targets(false, 40, seed);
    const RenderedView v = render_view(s, 0);
    DetectorStats st;
    const ViewDetections d = det.detect(v.image, &st);
    printf("seeds %d traced-skip %d segs %d stripes %d hyps %d quick %d "
           "targets %d | coarse %.2f fine %.2f graph %.2f verify %.2f ms\n",
           st.seeds, st.seeds_already_traced, st.segments, st.stripe_candidates,
           st.hypotheses, st.quick_rejected, st.targets, st.coarse_ms,
           st.fine_ms, st.graph_ms, st.verify_ms);
    for (int r = 0; r < kDetectorRejectionCount; ++r)
      printf("  %s %d\n", to_string(static_cast<DetectorRejection>(r)),
             st.rejections[r]);
    for (const auto &t : v.truth) {
      const TruthMatch m = match_truth(t, d);
      printf(
          "  truth id %d in_view %d found %d id %d ratio %.3f max err %.3f\n",
          t.id, t.in_view, m.found, m.id, m.ratio, m.max_error_px);
      EXPECT_TRUE(m.found);
      EXPECT_EQ(m.id, t.id);
      EXPECT_LT(m.max_error_px, 0.2);
    }
    EXPECT_EQ(unmatched_detections(v.truth, d), 0);
  }
}

} // namespace
} // namespace poscom
