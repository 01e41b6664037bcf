// Pixel corners of an image rectangle mapped onto a target plane: the one
// place the renderer undistorts, so it is made fast (analytic Newton steps,
// warm-started from the neighbouring corner).
#pragma once

#include "poscom/core/pinhole.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace poscom {

/// Corners (box.x - 0.5 + i, box.y - 0.5 + j), i <= width, j <= height, in
/// target-plane mm; valid = false where the ray misses the plane (behind
/// the camera, past the horizon) or the distortion cannot be inverted.
struct CornerGrid {
  int cols = 0;
  std::vector<Eigen::Vector2d> uv;
  std::vector<float> z_mm; // camera z of the plane point
  std::vector<char> valid;
};

/// `H_inv` maps a normalised ray (x, y, 1) to homogeneous target (u, v, w);
/// w > 0 in front of the camera.
CornerGrid map_corners(const PinholeCamera &cam, const Eigen::Matrix3d &H_inv,
                       const cv::Rect &box);

/// Inverse of cam.distort() by Newton with the analytic Jacobian, from
/// `start`; to the same 1e-13 residual as PinholeCamera::undistort.
std::optional<Eigen::Vector2d> undistort_from(const PinholeCamera &cam,
                                              const Eigen::Vector2d &xd,
                                              const Eigen::Vector2d &start);

} // namespace poscom
