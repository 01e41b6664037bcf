#include "poscom/cell/half_turn.h"

#include "poscom/cell/rotation.h"

#include <algorithm>
#include <cmath>

namespace poscom {

Eigen::Isometry3d labelled(const Station &s, bool flip) {
  return flip ? s.T_rig_target * half_turn_z() : s.T_rig_target;
}

namespace {

// Angle (rad) and screw translation (mm) of a relative motion.
struct Screw {
  double angle, pitch_mm;
};
Screw screw_of(const Eigen::Isometry3d &T) {
  const Eigen::Vector3d w = rotation_log(T.linear());
  const double a = w.norm();
  return {a, a > 1e-6 ? T.translation().dot(w / a) : 0.0};
}

// Disagreement of flange and target screws; noise scales 0.1 deg and 0.3 mm
// (robot and rig together), capped at 100 so that one bad station is one
// vote, not a veto.
double pair_cost(const Eigen::Isometry3d &A_ij, const Eigen::Isometry3d &B_ij) {
  const Screw a = screw_of(A_ij), b = screw_of(B_ij);
  const double c = std::abs(a.angle - b.angle) / (0.1 * M_PI / 180) +
                   std::abs(std::abs(a.pitch_mm) - std::abs(b.pitch_mm)) / 0.3;
  return std::min(c, 100.0);
}

} // namespace

std::vector<bool> initial_half_turns(HandEyeSetup setup,
                                     const std::vector<Station> &st) {
  const size_t n = st.size();
  // cost[i][j][d]: stations i and j with labellings differing (d = 1) or not.
  std::vector<std::vector<std::array<double, 2>>> cost(
      n, std::vector<std::array<double, 2>>(n, {0.0, 0.0}));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const Eigen::Isometry3d A_ij =
          st[i].T_base_flange.inverse() * st[j].T_base_flange;
      for (int d = 0; d < 2; ++d) {
        const Eigen::Isometry3d B_ij =
            b_of(setup, labelled(st[i], false)).inverse() *
            b_of(setup, labelled(st[j], d == 1));
        cost[i][j][d] = cost[j][i][d] = pair_cost(A_ij, B_ij);
      }
    }
  std::vector<bool> flip(n, false);
  for (size_t i = 1; i < n; ++i)
    flip[i] = cost[0][i][1] < cost[0][i][0];
  for (int sweep = 0; sweep < 4; ++sweep)
    for (size_t i = 0; i < n; ++i) {
      double c[2] = {0, 0};
      for (size_t j = 0; j < n; ++j)
        if (j != i)
          for (int f = 0; f < 2; ++f)
            c[f] += cost[i][j][(f == 1) != flip[j]];
      flip[i] = c[1] < c[0];
    }
  return flip;
}

} // namespace poscom
