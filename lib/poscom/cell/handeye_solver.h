// Hand-eye / robot-world calibration from paired stations (station_files.h)
// in either set-up (handeye_model.h): a closed-form start, then a joint
// Levenberg-Marquardt refinement of X and Y over all stations, each
// station's error whitened by its own covariance: the rig's noise plus the
// robot's repeatability carried through the station's geometry (a flange
// tilt moves a target 100 mm away by 100 mm * angle). The error is either
// the pose error (pose mode: the rig's covariance from the pose line, else
// the sigma options) or the reprojection error of the target's vertices in
// both views (reprojection mode, station_views.h). Huber loss, outlier
// stations flagged and left out, parameter standard deviations from the
// final normal equations.
#pragma once

#include "poscom/cell/handeye_model.h"
#include "poscom/cell/motion_check.h"
#include "poscom/cell/station_files.h"
#include "poscom/cell/station_views.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace poscom {

struct HandEyeOptions {
  HandEyeSetup setup = HandEyeSetup::EyeToHand;
  /// Noise as the rms magnitude of the 3-D error (each axis: value /
  /// sqrt(3)), as accuracies are quoted. Rig pose noise of one station:
  /// target position (mm) and orientation (deg), about 0.03 / 0.03 at 1 m.
  double target_sigma_mm = 0.03;
  double target_sigma_deg = 0.03;
  /// Rig position noise along the viewing ray / across it (rig_noise.h):
  /// about Z / baseline, 3 for the default rig at 1 m.
  double target_depth_ratio = 3;
  /// Pose mode: a station's own covariance (Station::rig_covariance, the
  /// pose line's) replaces the three sigmas above where it is present.
  bool use_pose_covariance = true;
  /// Reprojection mode when rig.model is set (every station needs views).
  RigCameras rig;
  /// Pixel noise per coordinate (px); 0: pooled from the stations' own
  /// pose fits (pooled_pixel_sigma).
  double pixel_sigma_px = 0;
  /// Robot repeatability: flange position (mm), orientation (deg).
  double robot_sigma_mm = 0.03;
  double robot_sigma_deg = 0.005;
  /// Huber threshold on a station's whitened error norm (1 = one sigma).
  double huber_k = 3.0;
  /// A station is flagged when its whitened squared error exceeds this
  /// (chi-square, 6 dof, p = 0.001; in reprojection mode the quantile of
  /// the same tail probability for 4n dof), times the data's own variance
  /// factor when that is above 1 (so too-small sigmas do not flag
  /// everything).
  double outlier_chi2 = 22.46;
  int max_iterations = 100;
  MotionCheckOptions motion;
};

struct StationResidual {
  std::string label;
  bool used = true;       ///< false: flagged as an outlier, left out
  bool half_turn = false; ///< the input pose was in the other labelling
  double position_mm = 0; ///< |measured - predicted target position|
  double rotation_deg = 0;
  double chi2 = 0; ///< whitened squared error (6 dof, or 4n)
  /// RMS distance of the predicted vertices from the detected ones over both
  /// views (px; reprojection mode only, else 0).
  double reprojection_px = 0;
};

struct HandEyeResult {
  HandEyeSetup setup = HandEyeSetup::EyeToHand;
  /// X on the flange, Y in the base (see handeye_model.h for the names).
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();
  /// The closed-form start, for comparison.
  Eigen::Isometry3d X_closed_form = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d Y_closed_form = Eigen::Isometry3d::Identity();
  /// Covariance of (X translation mm, X rotation rad, Y translation, Y
  /// rotation); translations in the parent frame, rotations as right
  /// increments (about the child frame's axes).
  Eigen::Matrix<double, 12, 12> covariance =
      Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Vector3d X_sigma_mm, X_sigma_deg, Y_sigma_mm, Y_sigma_deg;
  std::vector<StationResidual> stations;
  int used = 0, flagged = 0, iterations = 0;
  bool reprojection = false; ///< solved on the vertices' pixels
  /// Pose mode: stations weighted by their pose line's covariance (the
  /// others by the sigma options).
  int pose_covariances_used = 0;
  double pixel_sigma_px = 0;      ///< reprojection mode: the noise used
  double rms_reprojection_px = 0; ///< reprojection mode: used stations
  double rms_position_mm = 0, rms_rotation_deg = 0; ///< used stations
  double chi2_per_dof = 0;                          ///< used stations
};

/// Throws Error when the motion is not diverse enough (motion_problem's
/// message), when the stations disagree so that more than half would be
/// flagged, or on non-finite input.
HandEyeResult solve_handeye(const std::vector<Station> &stations,
                            const HandEyeOptions &o);

} // namespace poscom
