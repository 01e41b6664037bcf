// The stereo rig's position noise on one target pose: a stereo pair
// measures across the view far better than along it (depth from disparity:
// at 1 m with a 300 mm baseline about 3x worse), so the covariance is
// stretched along the ray from the rig to the target.
#pragma once

#include <Eigen/Core>

namespace poscom {

/// Covariance (mm^2) of a target position p_rig (rig frame) whose 3-D error
/// has rms magnitude sigma_mm, `depth_ratio` times larger along the ray than
/// across it (1: isotropic).
Eigen::Matrix3d rig_position_covariance(const Eigen::Vector3d &p_rig,
                                        double sigma_mm, double depth_ratio);

} // namespace poscom
