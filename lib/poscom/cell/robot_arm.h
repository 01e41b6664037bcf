// A 6-axis arm from standard Denavit-Hartenberg parameters, for simulated
// workcells: forward kinematics and a numerical inverse (damped least
// squares), enough to place a flange where a station needs it.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <random>

namespace poscom {

using JointAngles = Eigen::Matrix<double, 6, 1>; ///< rad

struct DhLink {
  double d_mm, a_mm, alpha_rad;
};

class RobotArm {
public:
  explicit RobotArm(const std::array<DhLink, 6> &links) : links_(links) {}
  /// Universal Robots UR5 (reach 850 mm).
  static RobotArm ur5();
  /// T_base_flange = prod Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
  Eigen::Isometry3d forward(const JointAngles &q) const;
  /// Joint angles reaching T_base_flange to 1e-6 mm / 1e-8 rad, tried from
  /// `start` (when given) and then `attempts` random starts; nullopt when
  /// out of reach.
  std::optional<JointAngles> inverse(const Eigen::Isometry3d &T_base_flange,
                                     std::mt19937 &rng, int attempts = 8,
                                     const JointAngles *start = nullptr) const;

private:
  std::optional<JointAngles> descend(const Eigen::Isometry3d &T,
                                     JointAngles q) const;
  std::array<DhLink, 6> links_;
};

} // namespace poscom
