// match_stereo: pair targets by id and the epipolar constraint, and pick
// each pair's vertex labelling (identity or half turn).
#include "poscom/stereo/locator.h"

#include <algorithm>
#include <cmath>

namespace poscom {

namespace {

struct Candidate {
  int l = -1, r = -1;
  bool half_turn = false;
  double rms_px = 0;
};

// RMS and worst epipolar distance of the 8 vertex pairs under a labelling.
void epipolar_fit(const StereoModel &model, const TargetDetection &a,
                  const TargetDetection &b,
                  const std::array<int, TargetGeometry::kVertexCount> &perm,
                  double &rms, double &worst) {
  double ss = 0;
  worst = 0;
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i) {
    const double d =
        model.epipolar_distance_px(a.vertices_px[i], b.vertices_px[perm[i]]);
    ss += d * d;
    // std::max drops a NaN second argument: a NaN vertex must fail the test.
    worst = std::isfinite(d) ? std::max(worst, d) : INFINITY;
  }
  rms = std::sqrt(ss / TargetGeometry::kVertexCount);
}

// Mean reprojection error of the 8 triangulated vertices; +inf on failure.
double
triangulation_fit(const StereoModel &model, const TargetDetection &a,
                  const TargetDetection &b,
                  const std::array<int, TargetGeometry::kVertexCount> &p) {
  double ss = 0;
  TriangulationOptions o;
  o.refine_iterations = 3;
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i) {
    const auto t = model.triangulate(a.vertices_px[i], b.vertices_px[p[i]], o);
    if (!t)
      return INFINITY;
    ss += t->reprojection_px * t->reprojection_px;
  }
  return std::sqrt(ss / TargetGeometry::kVertexCount);
}

} // namespace

std::vector<StereoPair> match_stereo(const StereoModel &model,
                                     const ViewDetections &left,
                                     const ViewDetections &right,
                                     const MatchOptions &opts,
                                     MatchStats *stats) {
  constexpr std::array<int, 8> kIdentity{0, 1, 2, 3, 4, 5, 6, 7};
  std::vector<Candidate> cands;
  for (int l = 0; l < int(left.targets.size()); ++l)
    for (int r = 0; r < int(right.targets.size()); ++r) {
      const auto &a = left.targets[l], &b = right.targets[r];
      if (a.id != b.id)
        continue;
      for (bool half : {false, true}) {
        double rms = 0, worst = 0;
        epipolar_fit(model, a, b, half ? TargetGeometry::kHalfTurn : kIdentity,
                     rms, worst);
        if (worst <= opts.max_epipolar_px)
          cands.push_back({l, r, half, rms});
      }
    }
  // Greedy one-to-one on the smallest epipolar RMS: the right choice when
  // true pairs lie well inside the tolerance and wrong ones well outside.
  std::sort(cands.begin(), cands.end(),
            [](const Candidate &x, const Candidate &y) {
              return x.rms_px < y.rms_px;
            });
  std::vector<char> used_l(left.targets.size(), 0),
      used_r(right.targets.size(), 0);
  std::vector<StereoPair> pairs;
  for (const Candidate &c : cands) {
    if (used_l[c.l] || used_r[c.r])
      continue;
    used_l[c.l] = used_r[c.r] = 1;
    StereoPair p;
    p.id = left.targets[c.l].id;
    p.left_index = c.l;
    p.right_index = c.r;
    // Both labellings can pass the epipolar test when the target's
    // diagonals lie near epipolar lines: let triangulation decide then.
    const auto &a = left.targets[c.l], &b = right.targets[c.r];
    const double e_id = triangulation_fit(model, a, b, kIdentity);
    const double e_ht =
        triangulation_fit(model, a, b, TargetGeometry::kHalfTurn);
    p.half_turn = e_ht < e_id;
    p.right_vertex = p.half_turn ? TargetGeometry::kHalfTurn : kIdentity;
    p.reprojection_px = std::min(e_id, e_ht);
    double worst = 0;
    epipolar_fit(model, a, b, p.right_vertex, p.epipolar_rms_px, worst);
    pairs.push_back(p);
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const StereoPair &x, const StereoPair &y) {
              return x.left_index < y.left_index;
            });
  if (stats) {
    stats->left_targets = int(left.targets.size());
    stats->right_targets = int(right.targets.size());
    stats->pairs = int(pairs.size());
    stats->unmatched_left = stats->left_targets - stats->pairs;
    stats->unmatched_right = stats->right_targets - stats->pairs;
    stats->half_turns = 0;
    for (const auto &p : pairs)
      stats->half_turns += p.half_turn;
  }
  return pairs;
}

} // namespace poscom
