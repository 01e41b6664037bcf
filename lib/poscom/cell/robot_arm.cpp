#include "poscom/cell/robot_arm.h"

#include "poscom/cell/handeye_model.h"

#include <Eigen/Dense>
#include <cmath>

namespace poscom {

RobotArm RobotArm::ur5() {
  return RobotArm({{{89.159, 0, M_PI / 2},
                    {0, -425.0, 0},
                    {0, -392.25, 0},
                    {109.15, 0, M_PI / 2},
                    {94.65, 0, -M_PI / 2},
                    {82.3, 0, 0}}});
}

Eigen::Isometry3d RobotArm::forward(const JointAngles &q) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    const DhLink &l = links_[i];
    T = T * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0, 0, l.d_mm) *
        Eigen::Translation3d(l.a_mm, 0, 0) *
        Eigen::AngleAxisd(l.alpha_rad, Eigen::Vector3d::UnitX());
  }
  return T;
}

std::optional<JointAngles> RobotArm::descend(const Eigen::Isometry3d &T,
                                             JointAngles q) const {
  // Rotation errors weighted as 500 mm lever arms: both matter alike.
  const double w_rot = 500;
  auto error = [&](const JointAngles &x) {
    Eigen::Matrix<double, 6, 1> e = pose_error(T, forward(x));
    e.tail<3>() *= w_rot;
    return e;
  };
  double lambda = 1.0;
  for (int it = 0; it < 200; ++it) {
    const Eigen::Matrix<double, 6, 1> e = error(q);
    if (e.head<3>().norm() < 1e-6 && e.tail<3>().norm() < 1e-8 * w_rot)
      return q;
    Eigen::Matrix<double, 6, 6> J;
    for (int k = 0; k < 6; ++k) {
      JointAngles d = q;
      d[k] += 1e-7;
      J.col(k) = (e - error(d)) / 1e-7; // d(-e)/dq
    }
    const Eigen::Matrix<double, 6, 6> H =
        J.transpose() * J + lambda * Eigen::Matrix<double, 6, 6>::Identity();
    const JointAngles step = H.ldlt().solve(J.transpose() * e);
    const JointAngles next = q + step;
    if (error(next).norm() < e.norm()) {
      q = next;
      lambda = std::max(lambda * 0.3, 1e-9);
    } else {
      lambda *= 10;
      if (lambda > 1e9)
        break;
    }
  }
  return std::nullopt;
}

std::optional<JointAngles> RobotArm::inverse(const Eigen::Isometry3d &T,
                                             std::mt19937 &rng, int attempts,
                                             const JointAngles *start) const {
  if (start)
    if (auto r = descend(T, *start))
      return r;
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int a = 0; a < attempts; ++a) {
    JointAngles q;
    for (int k = 0; k < 6; ++k)
      q[k] = u(rng);
    if (auto r = descend(T, q))
      return r;
  }
  return std::nullopt;
}

} // namespace poscom
