// Is the robot's motion rich enough for a hand-eye solve? Rotations about
// one axis only leave X's translation along that axis unknown, and no
// rotation leaves everything unknown; too few stations leave no way to
// find an outlier.
#pragma once

#include "poscom/cell/station_files.h"

#include <string>
#include <vector>

namespace poscom {

struct MotionCheckOptions {
  int min_stations = 4;
  /// The second-largest rms rotation component between stations (deg):
  /// the rotation about an axis other than the main one.
  double min_second_axis_deg = 3.0;
};

struct MotionSpread {
  /// rms rotation between stations along the principal axes (deg),
  /// largest first, and those axes in the flange frame.
  Eigen::Vector3d rms_deg = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes_flange = Eigen::Matrix3d::Identity();
};

/// Principal spread of the relative flange rotations A_i^-1 A_j.
MotionSpread motion_spread(const std::vector<Station> &stations);

/// Empty when the motion suffices, otherwise the message saying what motion
/// is missing.
std::string motion_problem(const std::vector<Station> &stations,
                           const MotionCheckOptions &o = {});

} // namespace poscom
