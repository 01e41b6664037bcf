// The two-camera model behind one interface: OpenCV's pinhole stereo pair or
// the thesis's DLT with polynomial lens correction (thesis 5.1-5.3).
//
// Every model reduces to the same linear core: an "ideal" (corrected) pixel
// per view and a 3x4 projection matrix P from the reference frame (mm) to it.
// Triangulation, the epipolar constraint and the linear stage are written
// once on that core; only distortion/correction and project() differ.
#pragma once

#include "poscom/core/edge_lens.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>

namespace poscom {

/// Result of triangulating one pixel pair.
struct Triangulation {
  /// Refined point in the model's reference frame (mm).
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  /// The linear stage (thesis 5.3 equations, SVD) before refinement (mm).
  Eigen::Vector3d linear_mm = Eigen::Vector3d::Zero();
  /// RMS reprojection error of point_mm over the 4 pixel coordinates (px).
  double reprojection_px = 0.0;
  /// Angle between the two viewing rays at the point (deg): near 0 the
  /// rays are close to parallel and depth is ill-conditioned.
  double parallax_deg = 0.0;
};

/// Limits of triangulate(); defaults suit f ~ 500..3000 px rigs.
struct TriangulationOptions {
  /// Below this ray angle (deg) depth is too ill-conditioned to trust.
  double min_parallax_deg = 0.2;
  /// Gauss-Newton iterations of the reprojection refinement (0 = linear).
  int refine_iterations = 10;
  /// Refinement stops when the step is below this (mm).
  double step_tolerance_mm = 1e-9;
};

/// Immutable after load; all methods are const and thread-safe.
class StereoModel {
public:
  virtual ~StereoModel();

  /// "pinhole" | "dlt".
  virtual std::string model_name() const = 0;
  /// The calibrated image size (px); 0 x 0 when the file gives none.
  virtual int image_width() const = 0;
  virtual int image_height() const = 0;
  /// False for a calibration whose file does not give its image size
  /// (OpenCV's stereo_calib sample files): the user of the model takes it
  /// from the stream, and holds later frames to that first size.
  bool image_size_known() const {
    return image_width() > 0 && image_height() > 0;
  }
  /// Frame of all 3D results: "left-camera" for pinhole (X_right = R X_left
  /// + T), "world" for dlt (the calibration's world, mm).
  virtual std::string reference_frame() const = 0;

  /// Reference-frame point (mm) -> measured (distorted) pixel in view 0
  /// (left) or 1 (right); nullopt when behind the camera or off the model.
  virtual std::optional<Eigen::Vector2d>
  project(int view, const Eigen::Vector3d &X) const = 0;

  /// Measured pixel -> ideal pixel: distortion removed (pinhole, same K) or
  /// the thesis polynomial correction applied (dlt). nullopt when the
  /// correction does not converge.
  virtual std::optional<Eigen::Vector2d>
  undistort(int view, const Eigen::Vector2d &px) const = 0;
  /// Inverse of undistort(): ideal pixel -> measured pixel; nullopt where
  /// it does not converge.
  virtual std::optional<Eigen::Vector2d>
  distort(int view, const Eigen::Vector2d &ideal_px) const = 0;

  /// Linear projection reference (mm, homogeneous) -> ideal pixel.
  virtual Eigen::Matrix<double, 3, 4> projection_matrix(int view) const = 0;

  /// T_reference_left: pose of the left camera's optical frame in the
  /// reference frame (identity for pinhole; from the RQ decomposition of the
  /// camera-1 DLT for dlt).
  virtual Eigen::Isometry3d reference_from_left() const = 0;

  /// Optional cell frame of the calibration file (`world_from_left`).
  virtual std::optional<Eigen::Isometry3d> world_from_left() const {
    return std::nullopt;
  }

  /// Thesis 5.3: four linear equations in (x, y, z) from the two corrected
  /// pixels, solved by SVD (homogeneous form, as cv::triangulatePoints), then
  /// Gauss-Newton on the reprojection error of the measured pixels. nullopt
  /// (never (0,0,0)) when ill-conditioned, at infinity, behind a camera, or
  /// a pixel cannot be corrected.
  virtual std::optional<Triangulation>
  triangulate(const Eigen::Vector2d &px_left, const Eigen::Vector2d &px_right,
              const TriangulationOptions &opts = {}) const;

  /// The linear stage alone on already-ideal pixels (no refinement).
  std::optional<Eigen::Vector3d>
  triangulate_linear_ideal(const Eigen::Vector2d &ideal_left,
                           const Eigen::Vector2d &ideal_right,
                           double *parallax_deg = nullptr) const;

  /// Distance (ideal px) of the right pixel from the epipolar line of the
  /// left pixel in the right view; +inf when a pixel cannot be corrected.
  double epipolar_distance_px(const Eigen::Vector2d &px_left,
                              const Eigen::Vector2d &px_right) const;

  /// The calibration is valid only for the image size it was made at: an
  /// element calls this with the stream size before locating. Throws
  /// poscom::Error("<calibration source>: image_width: calibrated for WxH,
  /// <what> is wxh") when they differ. A model whose size is not known
  /// accepts any size (the caller holds the stream to its first one).
  void check_image_size(int width_px, int height_px,
                        const std::string &what = "image") const;
  /// The file (or description) the model was loaded from, for messages.
  const std::string &source() const { return source_; }

  /// The calibration's own 1-sigma 3D position error (mm): RMS over its
  /// volume from its parameter covariance, as poscom-calibrate predicts it
  /// and writes it (`calibration_sigma_mm`); 0 when the file does not say.
  /// It moves a whole target alike, so a pose's residuals cannot show it:
  /// the locator adds it to each pose's position covariance.
  double calibration_sigma_mm() const { return calibration_sigma_mm_; }
  void set_calibration_sigma_mm(double sigma_mm) {
    calibration_sigma_mm_ = sigma_mm;
  }

protected:
  std::string source_ = "calibration";
  double calibration_sigma_mm_ = 0.0;
};

/// Image sizes a calibration may claim: 1..65536 px per side. Throws
/// poscom::Error("<source>: image_width|image_height: ...") otherwise.
void check_image_size_range(int width_px, int height_px,
                            const std::string &source);

/// Load a calibration (docs/calibration-files.md). `path` is one file,
/// read by extension: .yml/.yaml/.json/.xml -> cv::FileStorage with `model:
/// pinhole|dlt` (pinhole keys as cv::stereoCalibrate writes them; a file
/// without `model` but with K1..T is taken as pinhole) or Kalibr's
/// camchain.yaml (cam0, cam1); .txt -> the thesis 15-row coefficient file
/// (appendix C, see dlt_model.h). Or a comma-separated list of other tools'
/// files (foreign_calibration.h): "intrinsics.yml,extrinsics.yml" (OpenCV's
/// stereo_calib sample; no image size: image_size_known() is false),
/// "left.yaml,right.yaml[,extrinsics.yml]" (ROS camera_info). Lengths come
/// out in mm: a file's `units: m|mm` says its unit; Kalibr and ROS are
/// metres; a baseline under 5 in a file that does not say is refused as
/// looking like metres. Throws poscom::Error("<file>: <field>: <problem>").
std::shared_ptr<const StereoModel>
load_stereo_calibration(const std::string &path);

/// The model's lens correction of one view for the detector (undistort() /
/// distort() behind the EdgeLens interface), so that every model a
/// calibration file can hold also straightens edges before the line fit.
std::shared_ptr<const EdgeLens> edge_lens(std::shared_ptr<const StereoModel> m,
                                          int view);

/// Write a model to FileStorage (.yml/.yaml/.json) or, for dlt, the thesis
/// text layout (.txt). Throws poscom::Error when it cannot.
void save_stereo_calibration(const StereoModel &model, const std::string &path);

} // namespace poscom
