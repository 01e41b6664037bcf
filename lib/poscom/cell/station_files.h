// Reading a hand-eye data set: the robot's flange poses (ROBOT.csv) and the
// target poses of the stereo rig (pose JSON lines), paired into stations.
#pragma once

#include "poscom/cell/rotation.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace poscom {

/// One row of ROBOT.csv: the flange in the robot base, mm.
struct RobotRow {
  long frame = -1;     ///< `frame` column (-1 when the file has time_s)
  double time_s = NAN; ///< `time_s` column
  Eigen::Isometry3d T_base_flange = Eigen::Isometry3d::Identity();
  int line = 0; ///< 1-based line in the file, for messages
};

/// Header `frame|time_s,x_mm,y_mm,z_mm,<rotation columns>` (rotation_columns),
/// columns in any order, extra columns ignored. Throws Error naming the file,
/// line and column.
std::vector<RobotRow> load_robot_csv(const std::string &path,
                                     RotationFormat format);

/// One target's pose from one pose line.
struct TargetObservation {
  long frame = -1;
  int64_t pts_ns = -1;    ///< -1: null / missing
  double capture_s = NAN; ///< capture_utc as seconds since 1970, NaN if null
  std::string reference;  ///< the line's "reference": the rig frame
  Eigen::Isometry3d T_rig_target = Eigen::Isometry3d::Identity();
  /// The line's `covariance` of the pose (x, y, z mm; left rotation vector
  /// rad; rig frame), when it has one.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
  int line = 0;
};

/// Pose lines -> the pose of target `target_id` (-1: the line's only
/// target) per line that has it; `skipped` counts lines without it.
std::vector<TargetObservation> load_target_poses(const std::string &path,
                                                 int target_id,
                                                 int *skipped = nullptr);

/// The target's vertices as the rig's two cameras saw them at a station:
/// px_left[i] and px_right[i] are the images of points_target[i] (target
/// frame, mm, in the labelling of the station's T_rig_target). For the
/// reprojection mode of the hand-eye solve (station_views.h).
struct StationViews {
  std::vector<Eigen::Vector3d> points_target;
  std::vector<Eigen::Vector2d> px_left, px_right;
  bool empty() const { return points_target.empty(); }
};

/// A robot row and the rig's view of the target at that moment.
struct Station {
  std::string label; ///< "frame 12" or "t=3.250 s", for the report
  Eigen::Isometry3d T_base_flange = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_rig_target = Eigen::Isometry3d::Identity();
  /// The rig's covariance of T_rig_target (as TargetObservation's); without
  /// it the solver's sigma options stand for it.
  std::optional<Eigen::Matrix<double, 6, 6>> rig_covariance;
  StationViews views; ///< empty unless detections were given
  long frame = -1;    ///< the pose line's frame (-1: none)
};

/// Pairs rows with observations: by `frame` when every robot frame is
/// found among distinct pose-line frames, else in order when the counts
/// agree; by time (pts_ns, else capture_utc) within `tolerance_s` when the
/// robot file has time_s. Throws Error saying what did not pair.
std::vector<Station> pair_stations(const std::vector<RobotRow> &robot,
                                   const std::vector<TargetObservation> &obs,
                                   double tolerance_s);

} // namespace poscom
