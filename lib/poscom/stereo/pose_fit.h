// Fit the known target model to triangulated vertices (thesis 5.3 goes only
// as far as an in-plane angle; here the full 6-DoF pose): a rigid Kabsch fit
// in 3D, then Gauss-Newton on the reprojection error in both views, which
// weights the poorly determined depth correctly.
#pragma once

#include "poscom/stereo/stereo_model.h"

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

namespace poscom {

/// Rigid transform T (no scale) minimising sum |T * model_i - measured_i|^2
/// (Kabsch with the reflection guard); nullopt for fewer than 3 points or
/// collinear points. `rms_mm` gets the RMS residual.
std::optional<Eigen::Isometry3d>
fit_rigid(const std::vector<Eigen::Vector3d> &model,
          const std::vector<Eigen::Vector3d> &measured,
          double *rms_mm = nullptr);

struct PoseRefineOptions {
  /// Gauss-Newton iterations; the Kabsch start is within ~0.1 deg, so a few
  /// suffice.
  int iterations = 8;
  /// Stop when the step is below this (rad and mm alike).
  double step_tolerance = 1e-10;
};

/// Refine T_ref_target on the reprojection error of the model points
/// (target frame) against their pixels in view 0 and 1. Returns the RMS
/// reprojection error (px) after refinement, nullopt when a point leaves
/// the model (behind a camera); T is left unchanged then.
std::optional<double> refine_pose_reprojection(
    const StereoModel &model, const std::vector<Eigen::Vector3d> &points_target,
    const std::vector<Eigen::Vector2d> &px_left,
    const std::vector<Eigen::Vector2d> &px_right,
    Eigen::Isometry3d &T_ref_target, const PoseRefineOptions &opts = {});

/// Covariance of T_ref_target as the reprojection fit determines it:
/// sigma^2 (J^T J)^-1, J the derivative of the 4 pixel coordinates of each
/// point by the pose, sigma^2 the residual sum of squares over (4n - 6)
/// degrees of freedom. Order x, y, z (mm, the centre), rx, ry, rz (rad, a
/// rotation vector in the reference frame applied on the left), as
/// TargetPose::covariance. nullopt when a point does not project or the
/// fit is degenerate. Pixel noise only: a calibration error moves all
/// poses alike and is not in it.
std::optional<Eigen::Matrix<double, 6, 6>>
pose_covariance(const StereoModel &model,
                const std::vector<Eigen::Vector3d> &points_target,
                const std::vector<Eigen::Vector2d> &px_left,
                const std::vector<Eigen::Vector2d> &px_right,
                const Eigen::Isometry3d &T_ref_target);

/// RMS reprojection error of the model points placed by T (px); nullopt
/// when a point does not project.
std::optional<double>
reprojection_rms_px(const StereoModel &model,
                    const std::vector<Eigen::Vector3d> &points_target,
                    const std::vector<Eigen::Vector2d> &px_left,
                    const std::vector<Eigen::Vector2d> &px_right,
                    const Eigen::Isometry3d &T_ref_target);

/// The thesis's in-plane angle (5.3): direction of the line from p1 to p2
/// in the reference x-y plane, atan2(dy, dx), degrees.
double in_plane_angle_deg(const Eigen::Vector3d &p1, const Eigen::Vector3d &p2);

} // namespace poscom
