// Brightness calibration end to end: rendered images of targets with known
// ratios under varying lighting -> detector with a loose catalog -> probes
// -> trained catalog; then the detector with the trained catalog.
#include "poscom/core/error.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/train/brightness_training.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

using namespace poscom;

namespace {

// One entry spanning every plausible ratio: find targets, not name them.
Catalog loose_catalog() {
  CatalogEntry e;
  e.id = 0;
  e.ratio = 0.5;
  e.tolerance = 0.47;
  return Catalog({e}, "loose catalog");
}

struct Lighting {
  double gain;
  Eigen::Vector2d gradient;
  double blur;
};

const Lighting kLightings[] = {{0.45, {0.25, 0.0}, 0.6},
                               {0.7, {-0.2, 0.15}, 0.9},
                               {0.95, {0.0, -0.25}, 0.5}};

Scene lit_cell(const Lighting &l, uint64_t seed) {
  Scene s = make_default_cell();
  s.conditions.lighting_gain = l.gain;
  s.conditions.lighting_gradient = l.gradient;
  s.conditions.blur_sigma_px = l.blur;
  s.conditions.electrons_per_dn = 25;
  s.conditions.read_noise_dn = 1.0;
  s.conditions.supersampling = 4;
  s.conditions.clutter_count = 6;
  s.conditions.seed = seed;
  return s;
}

// The id of the true target nearest a detection (the user's labelling).
int label_of(const TargetDetection &d, const std::vector<TargetTruth> &truth) {
  int id = -1;
  double best = 8.0; // px
  for (const auto &t : truth)
    if ((t.center_px - d.center_px).norm() < best)
      best = (t.center_px - d.center_px).norm(), id = t.id;
  return id;
}

} // namespace

TEST(BrightnessTraining, RenderedTargetsTrainToTruthAndIdentify) {
  std::map<int, double> truth_ratio;
  for (const auto &t : make_default_cell().targets)
    truth_ratio[t.id] = t.ratio;
  const Detector finder(loose_catalog());
  std::vector<TargetMeasurement> measurements;
  int found = 0, expected = 0;
  for (size_t c = 0; c < std::size(kLightings); ++c) {
    const Scene scene = lit_cell(kLightings[c], 10 + c);
    for (int view = 0; view < 2; ++view) {
      const RenderedView rv = render_view(scene, view);
      for (const auto &t : rv.truth)
        expected += t.in_view;
      for (const auto &d : finder.detect(rv.image).targets) {
        const int id = label_of(d, rv.truth);
        ASSERT_GE(id, 0) << "detection far from every true target";
        TargetMeasurement m;
        m.id = id;
        m.camera = view ? "right" : "left";
        m.condition = "lighting " + std::to_string(c + 1);
        m.probes = probe_target(rv.image, d.vertices_px, {}, &m.stats);
        measurements.push_back(m);
        ++found;
      }
    }
  }
  // The loose-catalog search is the detector's; training needs every
  // target measured in most views, not all 42 (measured: 41 of 42).
  std::map<int, int> views_of;
  for (const auto &m : measurements)
    ++views_of[m.id];
  for (const auto &[id, n] : views_of)
    EXPECT_GE(n, 5) << "target " << id << " measured in too few views";
  EXPECT_GE(found, expected - 2);
  std::printf("loose catalog found %d of %d targets\n", found, expected);
  const TrainingOptions opt;
  const Catalog trained = trained_catalog(summarize_pooled(measurements, opt));
  ASSERT_EQ(trained.size(), truth_ratio.size());
  for (const auto &e : trained.entries()) {
    EXPECT_NEAR(e.ratio, truth_ratio[e.id], 0.005) << "target " << e.id;
    std::printf("target %2d: truth %.4f trained %.4f (%+.4f) tolerance "
                "%.4f stddev %.4f\n",
                e.id, truth_ratio[e.id], e.ratio, e.ratio - truth_ratio[e.id],
                e.tolerance, *e.ratio_stddev);
  }
  for (const auto &lc : check_linearity(measurements, nullptr, opt))
    EXPECT_TRUE(lc.warnings.empty()) << lc.warnings.front();

  // New images, other lighting and noise: every target found and named.
  const Detector detector(trained);
  int confusions = 0, identified = 0, in_view = 0;
  for (uint64_t seed : {101u, 102u}) {
    const Scene scene =
        lit_cell({0.6 + 0.2 * (seed - 101), {0.1, 0.2}, 0.7}, seed);
    for (int view = 0; view < 2; ++view) {
      const RenderedView rv = render_view(scene, view);
      for (const auto &t : rv.truth)
        in_view += t.in_view;
      for (const auto &d : detector.detect(rv.image).targets) {
        const int id = label_of(d, rv.truth);
        identified += id == d.id;
        confusions += id != d.id;
      }
    }
  }
  EXPECT_EQ(confusions, 0);
  EXPECT_EQ(identified, in_view);
  std::printf("identified %d of %d, %d confusions\n", identified, in_view,
              confusions);
}

TEST(BrightnessTraining, OverlappingTrainedRangesSayWhich) {
  std::vector<TargetMeasurement> m(2);
  for (int i = 0; i < 2; ++i) {
    m[i].id = 5 + i;
    m[i].camera = "A";
    for (int k = 0; k < 16; ++k) {
      BrightnessProbe p;
      p.ratio = 0.40 + 0.01 * i + 0.002 * (k % 5);
      p.max_brightness = 200, p.min_brightness = p.ratio * 200;
      p.gradient = 100;
      m[i].probes.push_back(p);
    }
  }
  try {
    trained_catalog(summarize_pooled(m, {}));
    FAIL();
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("trained catalog: "),
              std::string::npos);
    EXPECT_NE(std::string(e.what()).find("overlaps id 5"), std::string::npos)
        << e.what();
  }
  m[0].probes.clear();
  EXPECT_THROW(trained_catalog(summarize_pooled(m, {})), Error);
}

TEST(BrightnessTraining, BlackOffsetIsFlagged) {
  // A camera with a black level of 12 DN that nobody linearised: the ratio
  // drifts with the lighting.
  std::vector<TargetMeasurement> all;
  for (double gain : {0.3, 0.55, 0.9}) {
    Scene s = lit_cell({gain, {0, 0}, 0.6}, 7);
    s.conditions.black_level = 12;
    const RenderedView rv = render_view(s, 0);
    for (const auto &t : rv.truth) {
      TargetMeasurement m;
      m.id = t.id;
      m.camera = "A";
      m.probes = probe_target(rv.image, t.vertices_px, {});
      all.push_back(m);
    }
  }
  const auto lc = check_linearity(all, nullptr, {});
  ASSERT_EQ(lc.size(), 1u);
  ASSERT_TRUE(lc[0].black_offset_dn.has_value());
  EXPECT_NEAR(*lc[0].black_offset_dn, 12.0, 2.0);
  EXPECT_FALSE(lc[0].warnings.empty());
}
