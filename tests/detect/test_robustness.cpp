// Thesis 4.4 conditions: a shadow strip across a target, occluders over
// part of an edge or a whole edge, and the thesis's failures (figures 4.12
// and 4.13): two targets side by side, a target next to clutter of similar
// ratio -> no split target, no extra target.
#include "detect_scenes.h"

#include <gtest/gtest.h>

namespace poscom {
namespace {

using namespace poscom::test;

Scene single_target(int catalog_index, double inplane_deg, uint64_t seed) {
  Scene s = one_camera_scene(test_camera(false));
  const Catalog cat = Catalog::thesis_default();
  s.targets.push_back(
      make_target(cat.entries()[catalog_index],
                  card_pose({20, -10, 1000}, inplane_deg, 15, 30)));
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 2.0;
  s.conditions.seed = seed;
  return s;
}

// Image polygon: the quadrilateral between points a and b of the truth
// (a band of half width `half_px` along a -> b, extended by `extend`).
ImagePolygon band(const Eigen::Vector2d &a, const Eigen::Vector2d &b,
                  double half_px, double extend, double factor) {
  const Eigen::Vector2d u = (b - a).normalized(), n(-u.y(), u.x());
  const Eigen::Vector2d p = a - extend * u, q = b + extend * u;
  ImagePolygon poly;
  poly.factor = factor;
  poly.vertices_px = {p - half_px * n, q - half_px * n, q + half_px * n,
                      p + half_px * n};
  return poly;
}

// Half-brightness strips across the target, in four placements: oblique
// from stripe 0's outer side to stripe 1's (12 px half width, and 25 px),
// square across both stripes through their middle, and along the other
// diagonal, where the strip covers the gap's centre for most of its length.
enum class Strip { kOblique, kObliqueWide, kAcross, kOtherDiagonal };

ImagePolygon shadow_strip(const TargetTruth &t, Strip kind) {
  const auto &v = t.vertices_px;
  const Eigen::Vector2d a = 0.5 * (v[0] + v[3]), b = 0.5 * (v[5] + v[6]);
  switch (kind) {
  case Strip::kOblique:
    return band(a + 0.3 * (v[3] - a), b + 0.3 * (v[5] - b), 12, 80, 0.5);
  case Strip::kObliqueWide:
    return band(a + 0.3 * (v[3] - a), b + 0.3 * (v[5] - b), 25, 80, 0.5);
  case Strip::kAcross:
    return band(a, b, 10, 80, 0.5);
  case Strip::kOtherDiagonal:
    return band(v[3] + 0.2 * (v[0] - v[3]), v[5] + 0.2 * (v[6] - v[5]), 12, 80,
                0.5);
  }
  return {};
}

TEST(Robustness, ShadowStripAcrossTarget) {
  const char *const kName[] = {"oblique", "oblique wide", "across",
                               "other diagonal"};
  for (int kind = 0; kind < 4; ++kind) {
    for (int idx = 0; idx < 7; ++idx) {
      Scene s = single_target(idx, 25 + 40 * idx, 300 + idx);
      const TargetTruth t = project_truth(s, 0)[0];
      s.conditions.shadows.push_back(shadow_strip(t, Strip(kind)));
      const RenderedView v = render_view(s, 0);
      DetectorStats st;
      const ViewDetections d =
          Detector(Catalog::thesis_default()).detect(v.image, &st);
      const TruthMatch m = match_truth(v.truth[0], d);
      printf("shadow %s id %d: found %d id %d ratio %.3f max err %.3f px "
             "(hypotheses %d, quick-rejected %d, missing-edge %d, "
             "photometric %d)\n",
             kName[kind], t.id, m.found, m.id, m.ratio, m.max_error_px,
             st.hypotheses, st.quick_rejected,
             st.rejected(DetectorRejection::kMissingEdge),
             st.rejected(DetectorRejection::kPhotometric));
      EXPECT_TRUE(m.found) << kName[kind] << " id " << t.id;
      EXPECT_EQ(m.id, t.id) << kName[kind];
      EXPECT_LT(m.max_error_px, 0.3) << kName[kind] << " id " << t.id;
      EXPECT_EQ(unmatched_detections(v.truth, d), 0);
    }
  }
}

// A shadow whose edge runs along the target, through the middle of stripe 0
// or of the gap: the shadow edge then passes through the photometric
// samples. Found for ratios up to 0.56 (ids 1-10); the paler ids may be
// rejected (MISS, reported), never misnamed or misplaced.
TEST(Robustness, ShadowEdgeAlongTheTarget) {
  for (const bool through_gap : {false, true}) {
    for (int idx = 0; idx < 7; ++idx) {
      Scene s = single_target(idx, 25 + 40 * idx, 300 + idx);
      const TargetTruth t = project_truth(s, 0)[0];
      const auto &v = t.vertices_px;
      const Eigen::Vector2d e0 = through_gap ? 0.5 * (v[1] + v[4])
                                             : 0.5 * (v[0] + v[1]),
                            e3 = through_gap ? 0.5 * (v[2] + v[7])
                                             : 0.5 * (v[3] + v[2]);
      const Eigen::Vector2d out = 3.0 * (v[0] - v[1]),
                            u = 80 * (e3 - e0).normalized();
      ImagePolygon half;
      half.factor = 0.5;
      half.vertices_px = {e0 - u, e3 + u, e3 + out + u, e0 + out - u};
      s.conditions.shadows.push_back(half);
      const RenderedView r = render_view(s, 0);
      const ViewDetections d =
          Detector(Catalog::thesis_default()).detect(r.image);
      const TruthMatch m = match_truth(r.truth[0], d);
      printf("shadow edge along %s, id %d: found %d id %d max err %.3f px\n",
             through_gap ? "the gap" : "stripe 0", t.id, m.found, m.id,
             m.max_error_px);
      if (t.id <= 10) {
        EXPECT_TRUE(m.found) << "id " << t.id;
      }
      if (m.found) {
        EXPECT_EQ(m.id, t.id);
        EXPECT_LT(m.max_error_px, 0.3) << "id " << t.id;
      }
      EXPECT_EQ(unmatched_detections(r.truth, d), 0);
    }
  }
}

TEST(Robustness, OccluderOverPartOfAnEdge) {
  const Catalog cat = Catalog::thesis_default();
  for (int idx = 0; idx < 7; ++idx) {
    Scene s = single_target(idx, 10 + 50 * idx, 400 + idx);
    const TargetTruth t = project_truth(s, 0)[0];
    // A paper strip over 30 % of the outer long edge of stripe 0 (v0-v3),
    // in its middle third.
    const Eigen::Vector2d p0 = t.vertices_px[0], p3 = t.vertices_px[3];
    ImagePolygon occ =
        band(p0 + 0.35 * (p3 - p0), p0 + 0.65 * (p3 - p0), 6, 0, 0.6);
    s.conditions.occluders.push_back(occ);
    const RenderedView v = render_view(s, 0);
    const ViewDetections d = Detector(cat).detect(v.image);
    const TruthMatch m = match_truth(v.truth[0], d);
    printf("occluder id %d: found %d id %d max err %.3f px\n", t.id, m.found,
           m.id, m.max_error_px);
    EXPECT_TRUE(m.found) << "id " << t.id;
    EXPECT_EQ(m.id, t.id);
    EXPECT_LT(m.max_error_px, 0.3);
  }
}

TEST(Robustness, EdgeFullyHiddenNeverGivesWrongVertices) {
  const Catalog cat = Catalog::thesis_default();
  int detected = 0;
  for (int idx = 0; idx < 7; ++idx) {
    Scene s = single_target(idx, 70 + 45 * idx, 500 + idx);
    const TargetTruth t = project_truth(s, 0)[0];
    // Outer long edge of stripe 1 (v5-v6) hidden over its full length.
    s.conditions.occluders.push_back(
        band(t.vertices_px[5], t.vertices_px[6], 5, 6, 0.85));
    const RenderedView v = render_view(s, 0);
    const ViewDetections d = Detector(cat).detect(v.image);
    const TruthMatch m = match_truth(v.truth[0], d);
    detected += m.found;
    if (m.found) {
      EXPECT_EQ(m.id, t.id);
      EXPECT_LT(m.max_error_px, 0.5);
    }
    EXPECT_EQ(unmatched_detections(v.truth, d), 0);
  }
  printf("fully hidden edge: %d of 7 detected (rest rejected)\n", detected);
}

TEST(Robustness, TwoTargetsSideBySide) {
  // Figure 4.12: two cards touching, stripes parallel and aligned; also the
  // same id twice. Exactly two targets, never a split one.
  const Catalog cat = Catalog::thesis_default();
  for (int k = 0; k < 4; ++k) {
    Scene s = one_camera_scene(test_camera(false));
    const double card_w = 2 * 25.4 + 25.4 + 2 * 25.4;
    const int ia = k, ib = k % 2 ? k : k + 3;
    s.targets.push_back(make_target(
        cat.entries()[ia], card_pose({-card_w / 2, 0, 1000}, 0, 0, 0)));
    s.targets.push_back(make_target(cat.entries()[ib],
                                    card_pose({card_w / 2, 0, 1000}, 0, 0, 0)));
    s.conditions.blur_sigma_px = 0.7;
    s.conditions.read_noise_dn = 2.0;
    s.conditions.seed = 600 + k;
    const RenderedView v = render_view(s, 0);
    const ViewDetections d = Detector(cat).detect(v.image);
    EXPECT_EQ(d.targets.size(), 2u);
    for (const auto &t : v.truth) {
      const TruthMatch m = match_truth(t, d);
      EXPECT_TRUE(m.found);
      EXPECT_EQ(m.id, t.id);
      EXPECT_LT(m.max_error_px, 0.2);
    }
    EXPECT_EQ(unmatched_detections(v.truth, d), 0);
  }
}

TEST(Robustness, TargetNextToSimilarClutter) {
  // Figure 4.13: dark bars and blocks of the stripes' own reflectance next to
  // the card: the target is found once, nothing else.
  const Catalog cat = Catalog::thesis_default();
  for (int idx = 0; idx < 7; ++idx) {
    Scene s = single_target(idx, 0, 700 + idx);
    const TargetTruth t = project_truth(s, 0)[0];
    const double refl = 0.85 * cat.entries()[idx].ratio;
    const Eigen::Vector2d c = t.center_px;
    const Eigen::Vector2d ux =
        (t.vertices_px[5] - t.vertices_px[0]).normalized();
    const Eigen::Vector2d uy =
        (t.vertices_px[3] - t.vertices_px[0]).normalized();
    const double w = (t.vertices_px[1] - t.vertices_px[0]).norm();
    // A bar parallel to the stripes just beyond the card, a block above.
    s.conditions.occluders.push_back(band(c + 3.2 * w * ux - 1.0 * w * uy,
                                          c + 3.2 * w * ux + 1.0 * w * uy,
                                          0.5 * w, 0, refl));
    s.conditions.occluders.push_back(band(c - 0.9 * w * ux + 2.6 * w * uy,
                                          c + 0.9 * w * ux + 2.6 * w * uy,
                                          0.6 * w, 0, refl));
    s.conditions.background_reflectance = 0.8;
    const RenderedView v = render_view(s, 0);
    const ViewDetections d = Detector(cat).detect(v.image);
    const TruthMatch m = match_truth(v.truth[0], d);
    EXPECT_TRUE(m.found) << "id " << t.id;
    EXPECT_EQ(m.id, t.id);
    EXPECT_EQ(d.targets.size(), 1u) << "id " << t.id;
  }
}

} // namespace
} // namespace poscom
