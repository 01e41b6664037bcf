#include "poscom/cell/rig_noise.h"

#include <cmath>

namespace poscom {

Eigen::Matrix3d rig_position_covariance(const Eigen::Vector3d &p_rig,
                                        double sigma_mm, double depth_ratio) {
  // sigma^2 = 2 s_across^2 + s_along^2, s_along = ratio * s_across.
  const double across2 = sigma_mm * sigma_mm / (2 + depth_ratio * depth_ratio);
  const double n = p_rig.norm();
  const Eigen::Vector3d u =
      n > 1e-9 ? Eigen::Vector3d(p_rig / n) : Eigen::Vector3d::UnitZ();
  return across2 * (Eigen::Matrix3d::Identity() +
                    (depth_ratio * depth_ratio - 1) * u * u.transpose());
}

} // namespace poscom
