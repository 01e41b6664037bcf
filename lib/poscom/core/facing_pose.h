// The pose of a target card that faces a camera (CONVENTIONS.md "Target
// frame": target +z toward the camera, i.e. along camera -z), as every
// synthetic scene places its cards.
#pragma once

#include <Eigen/Geometry>

namespace poscom {

/// T_cam_target of a card centred at `position_mm` in the camera frame,
/// turned in its plane by `inplane_deg` (about target z), then tilted about
/// camera x by `tilt_x_deg` and about camera y by `tilt_y_deg`:
/// R = Ry(tilt_y) Rx(tilt_x) Rx(180 deg) Rz(inplane).
Eigen::Isometry3d facing_pose(const Eigen::Vector3d &position_mm,
                              double inplane_deg, double tilt_x_deg = 0,
                              double tilt_y_deg = 0);

} // namespace poscom
