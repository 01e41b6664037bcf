// What a stereo calibration reports (thesis 5.1 and beyond): residuals per
// camera, outliers, parameter standard deviations, predicted 3D
// uncertainty over the calibrated volume, and a residual-vector plot.
#pragma once

#include "poscom/stereo/camera_fit.h"
#include "poscom/stereo/correspondences.h"
#include "poscom/stereo/dlt_model.h"

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace poscom {

struct CalibrationOptions {
  /// Image size of both cameras; pixels outside it are refused (mismatched
  /// image size). Required.
  int image_width = 0;
  int image_height = 0;
  /// Thesis staged passes (linear DLT, lens polynomial, corrected pixels,
  /// again): 2 as in 5.1.
  int staged_passes = 2;
  /// Joint Levenberg-Marquardt refinement of every parameter afterwards.
  bool refine = true;
  /// DLT lens polynomial order: 3 is the thesis's cubic (and the only one
  /// the 15-row text file holds); 5 follows strong radial distortion
  /// closer, at 21 instead of 10 terms per axis.
  int lens_order = 3;
  /// DLT lens: the thesis's polynomial (lens_order) or a Brown lens (k1 k2
  /// p1 p2 k3 about the principal point; lens_order unused).
  DltLens dlt_lens = DltLens::kPolynomial;
  LmOptions lm;
  /// A point whose residual exceeds this many RMS is reported an outlier.
  double outlier_sigma = 3.0;
  /// Grid per axis over the calibrated volume for the 3D prediction.
  int uncertainty_grid = 5;
};

struct CameraReport {
  double rms_px = 0;       // RMS of the residual vector length
  double rms_coord_px = 0; // RMS per coordinate (rms_px / sqrt 2): compare
                           // this with a per-axis pixel noise sigma
  double worst_px = 0;
  int worst_index = -1;
  std::vector<Eigen::Vector2d> residuals_px; // model - measured, per point
  std::vector<int> outliers;                 // > outlier_sigma * rms_px
  std::vector<std::string> param_names;
  Eigen::VectorXd params;
  Eigen::VectorXd param_stddev;
  /// RMS after the thesis's staged solution, before refinement.
  double staged_rms_px = 0;
  LmStats lm;
};

struct CalibrationReport {
  std::string model;
  int points = 0;
  std::array<CameraReport, 2> cameras;
  /// Bounding box of the calibration points (mm).
  Eigen::Vector3d volume_min_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d volume_max_mm = Eigen::Vector3d::Zero();
  /// 1-sigma 3D position error over a grid of the volume from the parameter
  /// covariance alone: RMS and worst (mm).
  double predicted_rms_mm = 0;
  double predicted_worst_mm = 0;
  /// The median over the grid: the typical error inside the volume, where
  /// targets are (the RMS is led by the corners, 2-7x worse). What the
  /// calibration file keeps as calibration_sigma_mm.
  double predicted_median_mm = 0;
};

/// Refuse unusable input: too few points, NaN/inf, pixels outside the
/// image, coplanar world points (when `need_3d`). Throws poscom::Error.
void validate_correspondences(const std::vector<Correspondence> &c,
                              const CalibrationOptions &opts, int min_points,
                              bool need_3d, const std::string &source);

/// Fill rms/worst/outliers from the residuals of `fn` at `theta`.
void fill_camera_report(const CameraFunction &fn, const Eigen::VectorXd &theta,
                        const std::vector<Eigen::Vector3d> &X,
                        const std::vector<Eigen::Vector2d> &px,
                        double outlier_sigma, CameraReport &rep);

/// Predicted 3D uncertainty over a grid of [lo, hi] (grid points that fall
/// outside either image are skipped: no extrapolation): for each grid point the
/// parameter covariance of each camera is pushed through its projection and
/// the triangulation (first order). Fills the report's predicted_* fields.
void predict_3d_uncertainty(const std::array<CameraFunction, 2> &fn,
                            const std::array<Eigen::VectorXd, 2> &theta,
                            const std::array<Eigen::MatrixXd, 2> &cov, int grid,
                            int image_width, int image_height,
                            CalibrationReport &rep);

/// Human-readable report (several lines).
std::string format_report(const CalibrationReport &rep);

/// Residual vectors per camera, side by side, magnified by `scale` with a
/// scale bar (cv::arrowedLine). 8-bit BGR image.
cv::Mat plot_residuals(const CalibrationReport &rep,
                       const std::vector<Correspondence> &c, int image_width,
                       int image_height, double scale = 0.0);

} // namespace poscom
