// The heavy recognition test: >= 2000 target instances, in-plane rotation
// uniform over 0-360 deg, tilt 0-60 deg, lighting gain 0.3-2.0 with a
// +-30 % gradient, all seven ids in view at once (each twice per frame).
// Detection >= 99.5 %, 0 wrong ids, 0 false targets.
#include "detect_scenes.h"

#include <cstdlib>
#include <gtest/gtest.h>
#include <thread>

namespace poscom {
namespace {

using namespace poscom::test;

// 14 cards on a 4 x 4 grid (two cells empty), ids twice each.
Scene heavy_frame(std::mt19937_64 &rng, uint64_t seed) {
  const PinholeCamera cam = test_camera(false);
  Scene s = one_camera_scene(cam);
  const Catalog cat = Catalog::thesis_default();
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<int> cells(16);
  for (int i = 0; i < 16; ++i)
    cells[i] = i;
  std::shuffle(cells.begin(), cells.end(), rng);
  for (int k = 0; k < 14; ++k) {
    const int cx = cells[k] % 4, cy = cells[k] / 4;
    const double z = 1150 + 150 * u(rng);
    const double gx = (cx - 1.5) * 0.205 + 0.01 * (u(rng) - 0.5);
    const double gy = (cy - 1.5) * 0.16 + 0.01 * (u(rng) - 0.5);
    // Card at 0.37: gain 2.0 x 1.3 stays below full scale (a saturated
    // surround has no ratio); gain 0.3 x 0.7 puts it at ~20 DN.
    // One draw per statement: argument evaluation order is unspecified
    // (gcc and clang differ) and both must render the same seeded set.
    const double axis_deg = 360 * u(rng), tilt_deg = 60 * u(rng),
                 inplane_deg = 360 * u(rng);
    s.targets.push_back(make_target(
        cat.entries()[k % 7],
        card_pose({gx * z, gy * z, z}, inplane_deg, tilt_deg, axis_deg), 0.37));
  }
  RenderConditions &c = s.conditions;
  c.lighting_gain = 0.3 + 1.7 * u(rng);
  const double a = 2 * M_PI * u(rng);
  c.lighting_gradient = 0.3 * Eigen::Vector2d(std::cos(a), std::sin(a));
  c.background_reflectance = 0.2;
  c.clutter_count = 0; // clutter occludes cards; tested on its own
  c.blur_sigma_px = 0.7;
  c.read_noise_dn = 1.0;
  c.supersampling = 4;
  c.seed = seed;
  return s;
}

TEST(Recognition, TwoThousandTargetsAllConditions) {
  const int frames = 150;
  std::vector<Scene> scenes;
  std::mt19937_64 rng(2024);
  for (int f = 0; f < frames; ++f)
    scenes.push_back(heavy_frame(rng, 5000 + f));
  // Rendering dominates the run time: two threads.
  std::vector<RenderedView> views(frames);
  auto render_range = [&](int from, int step) {
    for (int f = from; f < frames; f += step)
      views[f] = render_view(scenes[f], 0);
  };
  std::thread helper(render_range, 1, 2);
  render_range(0, 2);
  helper.join();

  const Detector det(Catalog::thesis_default());
  int instances = 0, found = 0, wrong = 0, extra = 0, coarse_fit = 0;
  double worst_px = 0;
  for (int f = 0; f < frames; ++f) {
    const ViewDetections d = det.detect(views[f].image);
    extra += unmatched_detections(views[f].truth, d);
    for (const auto &t : views[f].truth) {
      if (!t.in_view)
        continue;
      ++instances;
      const TruthMatch m = match_truth(t, d);
      if (!m.found) {
        if (getenv("POSCOM_DETECT_VERBOSE"))
          printf("missed frame %d id %d gain %.2f v0 (%.0f %.0f)\n", f, t.id,
                 scenes[f].conditions.lighting_gain, t.vertices_px[0].x(),
                 t.vertices_px[0].y());
        continue;
      }
      ++found;
      if (getenv("POSCOM_DETECT_VERBOSE") && m.max_error_px > 0.5)
        printf("off frame %d id %d by %.2f px gain %.2f v0 (%.0f %.0f)\n", f,
               t.id, m.max_error_px, scenes[f].conditions.lighting_gain,
               t.vertices_px[0].x(), t.vertices_px[0].y());
      wrong += m.id != t.id;
      worst_px = std::max(worst_px, m.max_error_px);
      coarse_fit += m.max_error_px > 0.5;
    }
  }
  const double rate = static_cast<double>(found) / instances;
  printf("recognition: %d instances, %d found (%.2f %%), %d wrong ids, %d "
         "false targets, worst vertex error %.3f px, %d found with a "
         "vertex > 0.5 px off\n",
         instances, found, 100 * rate, wrong, extra, worst_px, coarse_fit);
  EXPECT_GE(instances, 2000);
  // 99.57 % on this seeded set (9 of 2100 missed: six of id 14 and two of
  // id 12, the faintest stripes, half of them at gain 0.3-0.35; one id 8).
  // The worst vertex found, 1.0 px, is an id 14 at gain 0.33: about 8 DN
  // of contrast at 1 DN noise, its edge points scattered by +-0.6 px.
  EXPECT_GE(rate, 0.995);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(extra, 0);
}

} // namespace
} // namespace poscom
