// Pinhole stereo pair as cv::stereoCalibrate returns it: K1, D1, K2, D2, R,
// T with X_right = R * X_left + T (mm). Results are in the left camera frame.
//
// FileStorage keys (YAML or JSON; a file OpenCV tools wrote loads as is):
//   model: pinhole            (optional when K1..T are present)
//   image_width, image_height (int; or image_size: [w, h])
//   K1, K2 (3x3; M1, M2 accepted as OpenCV's stereo_calib sample names them)
//   D1, D2 (4 or 5 coefficients k1 k2 p1 p2 [k3]; 8 or more is refused: the
//           shared PinholeCamera implements OpenCV's 5-term model)
//   R (3x3, or 3x1 Rodrigues), T (3x1, mm)
//   world_from_left (optional 4x4, mm): T_world_left of the cell frame.
#pragma once

#include "poscom/core/pinhole.h"
#include "poscom/stereo/stereo_model.h"

#include <opencv2/core/persistence.hpp>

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
  /// equal for both views); throws poscom::Error naming `source`.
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

/// Read the keys above from an open FileStorage; errors name `source`.
PinholeStereo read_pinhole_stereo(const cv::FileStorage &fs,
                                  const std::string &source);
void write_pinhole_stereo(cv::FileStorage &fs, const PinholeStereo &p);

} // namespace poscom
