// Pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3 and the
// optional rational, thin-prism and tilted-sensor terms), shared by the
// renderer and the stereo code so both project a point the same way.
// Pixel convention: lib/CONVENTIONS.md.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace poscom {

struct PinholeCamera {
  int width = 0;
  int height = 0;
  /// Camera matrix [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  /// OpenCV order: k1, k2, p1, p2, k3.
  Eigen::Matrix<double, 5, 1> D = Eigen::Matrix<double, 5, 1>::Zero();
  /// OpenCV's coefficients 6..14: k4 k5 k6 (rational), s1 s2 s3 s4 (thin
  /// prism), tau_x tau_y (tilted sensor, rad); zero for the 5-term model.
  /// Kept apart from D so the 5-term code and files stay as they are.
  Eigen::Matrix<double, 9, 1> D_more = Eigen::Matrix<double, 9, 1>::Zero();

  /// Normalised undistorted coordinates (x/z, y/z) -> distorted normalised.
  Eigen::Vector2d distort(const Eigen::Vector2d &xn) const;
  /// Inverse of distort() by Newton iteration to 1e-12; nullopt when it does
  /// not converge (far outside the image, where the model folds over).
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d &xd) const;

  /// Camera-frame point (mm, z > 0) -> pixel. nullopt behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d &X_cam) const;
  /// Pixel -> normalised undistorted coordinates (a ray (x, y, 1)).
  std::optional<Eigen::Vector2d>
  pixel_to_normalized(const Eigen::Vector2d &px) const;
  /// Normalised coordinates -> pixel of the distortion-free camera (same K).
  Eigen::Vector2d normalized_to_ideal_pixel(const Eigen::Vector2d &xn) const;

  bool has_distortion() const { return !D.isZero(0.0) || !D_more.isZero(0.0); }

  /// The coefficients in OpenCV's layout, with the fewest of its counts (5,
  /// 8, 12 or 14) that holds every non-zero one.
  Eigen::VectorXd distortion_coefficients() const;
  /// Sets D and D_more from 4, 5, 8, 12 or 14 OpenCV coefficients; false
  /// (nothing set) for any other count.
  bool set_distortion_coefficients(const std::vector<double> &d);
};

/// The same point in an image `scale` times as wide and high (a resized
/// view): pixel edges scale, pixel centres are at the integers.
inline Eigen::Vector2d scaled_pixel(const Eigen::Vector2d &px, double scale) {
  return (px.array() + 0.5) * scale - 0.5;
}

} // namespace poscom
