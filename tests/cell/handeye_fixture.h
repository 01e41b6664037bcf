// Shared by the hand-eye test and bench: trial k of a seeded series, the
// simulated UR5 cell (handeye_simulation.h, seed 1000 + k) solved by the
// project's solver in the same set-up, and the angle between rotations.
#pragma once

#include "poscom/cell/handeye_simulation.h"
#include "poscom/cell/handeye_solver.h"
#include "poscom/cell/rotation.h"

#include <cmath>

namespace poscom::test {

struct HandEyeTrial {
  HandEyeSim sim;
  HandEyeResult result;
};

/// Trial k: the stations simulated with seed 1000 + k, `outliers` of them
/// with the robot off, and the solve of them.
inline HandEyeTrial handeye_trial(HandEyeSetup setup, int outliers, int k) {
  HandEyeSimOptions so;
  so.setup = setup;
  so.seed = 1000 + k;
  so.outlier_stations = outliers;
  HandEyeTrial t{simulate_handeye(so), {}};
  HandEyeOptions o;
  o.setup = setup;
  t.result = solve_handeye(t.sim.stations, o);
  return t;
}

/// The angle between two rotations, degrees.
inline double angle_deg(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b) {
  return rotation_angle(a * b.transpose()) * 180 / M_PI;
}

} // namespace poscom::test
