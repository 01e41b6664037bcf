// Least squares on one camera's reprojection error, whatever its model:
// Levenberg-Marquardt with a numeric Jacobian, residual statistics and the
// parameter covariance sigma^2 (J^T J)^-1. Calibration of both models and
// the 3D uncertainty prediction share it.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace poscom {

/// Pixel of world point X under parameters theta; nullopt if it does not
/// project.
using CameraFunction = std::function<std::optional<Eigen::Vector2d>(
    const Eigen::VectorXd &theta, const Eigen::Vector3d &X)>;

struct LmOptions {
  int max_iterations = 100;
  /// Stop when the cost falls by less than this fraction in an iteration.
  double relative_tolerance = 1e-12;
  /// Progress line per iteration (nullptr: silent).
  std::function<void(const std::string &)> progress;
  std::string label = "camera";
};

struct LmStats {
  int iterations = 0;
  double initial_rms_px = 0;
  double final_rms_px = 0;
};

/// Residual vector (2 per point, pixels); nullopt when a point fails.
std::optional<Eigen::VectorXd>
reprojection_residuals(const CameraFunction &fn, const Eigen::VectorXd &theta,
                       const std::vector<Eigen::Vector3d> &X,
                       const std::vector<Eigen::Vector2d> &px);

/// Numeric (central) Jacobian of the residuals in theta.
std::optional<Eigen::MatrixXd>
residual_jacobian(const CameraFunction &fn, const Eigen::VectorXd &theta,
                  const std::vector<Eigen::Vector3d> &X,
                  const std::vector<Eigen::Vector2d> &px);

/// Levenberg-Marquardt from theta; returns false (theta untouched) when the
/// start does not project every point.
bool levenberg_marquardt(const CameraFunction &fn, Eigen::VectorXd &theta,
                         const std::vector<Eigen::Vector3d> &X,
                         const std::vector<Eigen::Vector2d> &px,
                         const LmOptions &opts = {}, LmStats *stats = nullptr);

/// sigma^2 (J^T J)^-1 with sigma^2 = |r|^2 / (2n - p); pseudo-inverse, so
/// a gauge freedom shows as zero rather than as a failure.
Eigen::MatrixXd parameter_covariance(const CameraFunction &fn,
                                     const Eigen::VectorXd &theta,
                                     const std::vector<Eigen::Vector3d> &X,
                                     const std::vector<Eigen::Vector2d> &px);

} // namespace poscom
