// Shared by the hand-eye test and bench: trial k of a seeded series, the
// simulated UR5 cell (handeye_simulation.h, seed 1000 + k) solved by the
// project's solver in the same set-up, and the angle between rotations.
#pragma once

#include "poscom/cell/handeye_simulation.h"
#include "poscom/cell/handeye_solver.h"
#include "poscom/cell/rotation.h"

#include <cmath>
#include <vector>

namespace poscom::test {

struct HandEyeTrial {
  HandEyeSim sim;
  HandEyeResult result;
};

/// How the rig measures and how the solve uses it.
enum class RigMode {
  PoseNoise,      ///< pose-level noise, solved on poses with the sigmas
  PoseSigmas,     ///< measured vertices; solved on poses with the sigmas
  PoseCovariance, ///< measured vertices; on poses with their covariance
  Reprojection,   ///< measured vertices; on the vertices' pixels
};

/// The vertex noise of the measured modes (px, rms of the 2-D error): the
/// detector's on the default cell at noise 1 DN, blur 0.6 px is 0.023 px,
/// on independent renders 0.029 px.
constexpr double kVertexSigmaPx = 0.03;

/// The stations of `so` (setup, seed, ...) solved in `mode`.
inline HandEyeTrial handeye_trial(HandEyeSimOptions so, RigMode mode) {
  if (mode != RigMode::PoseNoise) {
    so.vertex_sigma_px = kVertexSigmaPx;
    so.fixture_targets = 5;
  }
  HandEyeTrial t{simulate_handeye(so), {}};
  HandEyeOptions o;
  o.setup = so.setup;
  o.robot_sigma_mm = so.robot_sigma_mm; // the robot's noise is known
  o.robot_sigma_deg = so.robot_sigma_deg;
  o.use_pose_covariance = mode == RigMode::PoseCovariance;
  if (mode == RigMode::Reprojection)
    o.rig.model = t.sim.rig.get();
  t.result = solve_handeye(t.sim.stations, o);
  return t;
}

/// Trial k: the stations simulated with seed 1000 + k, `outliers` of them
/// with the robot off, and the solve of them.
inline HandEyeTrial handeye_trial(HandEyeSetup setup, int outliers, int k,
                                  RigMode mode = RigMode::PoseNoise) {
  HandEyeSimOptions so;
  so.setup = setup;
  so.seed = 1000 + k;
  so.outlier_stations = outliers;
  return handeye_trial(so, mode);
}

/// Fixture position errors in the robot base (eye-to-hand): each fixture as
/// the rig measured it, moved by the solved T_base_rig, against the truth.
inline std::vector<double> fixture_errors_mm(const HandEyeTrial &t) {
  std::vector<double> e;
  for (size_t i = 0; i < t.sim.fixtures.size(); ++i)
    e.push_back(((t.result.Y * t.sim.fixtures[i].T_rig_target).translation() -
                 (t.sim.Y_true * t.sim.fixtures_rig_true[i]).translation())
                    .norm());
  return e;
}

/// The angle between two rotations, degrees.
inline double angle_deg(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b) {
  return rotation_angle(a * b.transpose()) * 180 / M_PI;
}

} // namespace poscom::test
