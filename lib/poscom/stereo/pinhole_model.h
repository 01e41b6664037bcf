// Pinhole stereo pair as cv::stereoCalibrate returns it: K1, D1, K2, D2, R,
// T with X_right = R * X_left + T (mm). Results are in the left camera frame.
//
// FileStorage keys (YAML or JSON; a file OpenCV tools wrote loads as is):
//   model: pinhole            (optional when K1..T are present)
//   image_width, image_height (int; or image_size: [w, h])
//   K1, K2 (3x3; M1, M2 accepted as OpenCV's stereo_calib sample names them)
//   D1, D2 (4, 5, 8, 12 or 14 coefficients in OpenCV's order: k1 k2 p1 p2
//           k3, k4 k5 k6 (rational), s1..s4 (thin prism), tau_x tau_y)
//   R (3x3, or 3x1 Rodrigues), T (3x1, mm)
//   units (optional "mm" | "m"): the unit of T; without it a baseline
//           below 5 is refused as looking like metres
//   world_from_left (optional 4x4, mm): T_world_left of the cell frame.
// Other layouts (OpenCV's stereo_calib sample, ROS, Kalibr):
// foreign_calibration.h.
#pragma once

#include "poscom/core/pinhole.h"
#include "poscom/stereo/stereo_model.h"

#include <opencv2/core/persistence.hpp>
#include <optional>
#include <string>
#include <vector>

namespace poscom {

struct PinholeStereo {
  PinholeCamera left;
  PinholeCamera right;
  /// X_right = R * X_left + T (mm).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  std::optional<Eigen::Isometry3d> world_from_left;
};

class PinholeStereoModel : public StereoModel {
public:
  /// Validates (finite, positive focal lengths, R a rotation, image size
  /// equal for both views; 0 x 0 for a file without one, see
  /// StereoModel::image_size_known); throws poscom::Error naming `source`.
  explicit PinholeStereoModel(PinholeStereo params,
                              const std::string &source = "pinhole model");

  std::string model_name() const override { return "pinhole"; }
  int image_width() const override { return p_.left.width; }
  int image_height() const override { return p_.left.height; }
  std::string reference_frame() const override { return "left-camera"; }
  std::optional<Eigen::Vector2d>
  project(int view, const Eigen::Vector3d &X) const override;
  std::optional<Eigen::Vector2d>
  undistort(int view, const Eigen::Vector2d &px) const override;
  std::optional<Eigen::Vector2d>
  distort(int view, const Eigen::Vector2d &ideal_px) const override;
  Eigen::Matrix<double, 3, 4> projection_matrix(int view) const override;
  Eigen::Isometry3d reference_from_left() const override {
    return Eigen::Isometry3d::Identity();
  }
  std::optional<Eigen::Isometry3d> world_from_left() const override {
    return p_.world_from_left;
  }

  const PinholeStereo &params() const { return p_; }
  const PinholeCamera &camera(int view) const {
    return view == 0 ? p_.left : p_.right;
  }

private:
  PinholeStereo p_;
};

/// Checks one camera (finite, K a camera matrix, focal length in range);
/// throws "<source>: <field>: <problem>".
void validate_pinhole_camera(const PinholeCamera &c, const std::string &source,
                             const std::string &field);
/// Sets c's distortion from OpenCV's 4, 5, 8, 12 or 14 coefficients (other
/// counts only when every value past k3 is 0); throws naming `field`.
void set_distortion(PinholeCamera &c, const std::vector<double> &d,
                    const std::string &source, const std::string &field);

/// A baseline shorter than this, in a file that does not give its units,
/// looks like metres.
constexpr double kMetreLikeBaseline = 5.0;
/// Whether a format is in metres by its own convention (Kalibr, ROS).
enum class Metres { no, yes };
/// The factor that brings the translation T (field `field` of `source`) to
/// mm: `units` ("m" | "mm", from `units_source`) when given, else the
/// format's convention. Throws when a baseline of a file that does not say
/// looks like the other unit, naming the file, the field and the fix.
double units_to_mm(const std::optional<std::string> &units,
                   Metres default_metres, const Eigen::Vector3d &T,
                   const std::string &source, const std::string &field,
                   const std::string &units_source);

/// `image_width`/`image_height` (or `image_size`); throws when missing.
void read_image_size(const cv::FileStorage &fs, const std::string &source,
                     int &w, int &h);
/// Camera `index` (1 left, 2 right): K<index> (or M<index>) and D<index>.
PinholeCamera read_pinhole_camera(const cv::FileStorage &fs, int index,
                                  int width, int height,
                                  const std::string &source);
/// `R`: 3x3, or a 3-vector (Rodrigues).
Eigen::Matrix3d read_rotation(const cv::FileStorage &fs,
                              const std::string &source);
/// The optional `units` field.
std::optional<std::string> read_units(const cv::FileStorage &fs,
                                      const std::string &source);

/// Read the keys above from an open FileStorage; errors name `source`.
PinholeStereo read_pinhole_stereo(const cv::FileStorage &fs,
                                  const std::string &source);
void write_pinhole_stereo(cv::FileStorage &fs, const PinholeStereo &p);

} // namespace poscom
