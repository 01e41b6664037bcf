#include "poscom/stereo/rig_placement.h"

#include "poscom/stereo/pose_fit.h"

#include <algorithm>
#include <cmath>

namespace poscom {

namespace {

using Verts = std::array<Eigen::Vector3d, TargetGeometry::kVertexCount>;

struct Seen {
  Verts model_frame; // fitted vertices in the model frame
  Verts world;       // the map's vertices
  bool half = false; // use our vertex kHalfTurn[i] for map vertex i
};

Eigen::Vector3d ours(const Seen &s, int i) {
  return s.model_frame[s.half ? TargetGeometry::kHalfTurn[i] : i];
}

double target_rms(const Seen &s, const Eigen::Isometry3d &T) {
  double ss = 0;
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
    ss += (T * ours(s, i) - s.world[i]).squaredNorm();
  return std::sqrt(ss / TargetGeometry::kVertexCount);
}

std::optional<Eigen::Isometry3d> fit_all(const std::vector<Seen> &seen,
                                         double *rms) {
  std::vector<Eigen::Vector3d> a, b;
  for (const Seen &s : seen)
    for (int i = 0; i < TargetGeometry::kVertexCount; ++i) {
      a.push_back(ours(s, i));
      b.push_back(s.world[i]);
    }
  return fit_rigid(a, b, rms);
}

// Choose every target's half turn given the first one's, then fit.
std::optional<Eigen::Isometry3d> fit_labelled(std::vector<Seen> &seen,
                                              bool first_half, double *rms) {
  seen[0].half = first_half;
  const auto T0 = fit_all({seen[0]}, nullptr);
  if (!T0)
    return std::nullopt;
  for (size_t k = 1; k < seen.size(); ++k) {
    seen[k].half = false;
    const double e0 = target_rms(seen[k], *T0);
    seen[k].half = true;
    const double e1 = target_rms(seen[k], *T0);
    seen[k].half = e1 < e0;
  }
  return fit_all(seen, rms);
}

} // namespace

std::optional<Eigen::Isometry3d>
place_rig(const FramePoses &poses, const WorldMap &map, const Catalog &catalog,
          double outlier_mm, LocateStats &stats) {
  std::vector<Seen> seen;
  for (const TargetPose &p : poses.targets) {
    const MappedTarget *m = map.find(p.id);
    if (!m)
      continue;
    const CatalogEntry *e = catalog.find(p.id);
    const TargetGeometry g = e ? e->geometry : TargetGeometry{};
    const auto v = g.vertices_mm();
    Seen s;
    for (int i = 0; i < TargetGeometry::kVertexCount; ++i) {
      s.model_frame[i] = p.T_ref_target * v[i];
      s.world[i] =
          m->vertices_measured ? m->vertices_mm[i] : m->T_world_target * v[i];
    }
    seen.push_back(s);
  }
  if (seen.empty())
    return std::nullopt;
  stats.world_half_turn_ambiguous = seen.size() == 1;
  std::optional<Eigen::Isometry3d> best;
  while (!seen.empty()) {
    double rms_a = INFINITY, rms_b = INFINITY;
    std::vector<Seen> a = seen, b = seen;
    const auto Ta = fit_labelled(a, false, &rms_a);
    const auto Tb =
        seen.size() > 1 ? fit_labelled(b, true, &rms_b) : std::nullopt;
    const bool use_b = Tb && (!Ta || rms_b < rms_a);
    best = use_b ? Tb : Ta;
    if (!best)
      return std::nullopt;
    seen = use_b ? b : a;
    stats.world_fit_rms_mm = use_b ? rms_b : rms_a;
    // Drop the worst target if it has moved; refit with the rest.
    size_t worst = 0;
    double worst_rms = -1;
    for (size_t k = 0; k < seen.size(); ++k) {
      const double r = target_rms(seen[k], *best);
      if (r > worst_rms) {
        worst_rms = r;
        worst = k;
      }
    }
    if (worst_rms <= outlier_mm || seen.size() <= 2)
      break;
    seen.erase(seen.begin() + long(worst));
    ++stats.world_targets_dropped;
  }
  stats.world_targets_used = int(seen.size());
  return best;
}

} // namespace poscom
