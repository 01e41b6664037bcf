// Plane homography target model (mm) -> image (px), the model that every
// hypothesis is verified against.
#pragma once

#include "poscom/core/target.h"

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

namespace poscom {

/// Normalised DLT (Hartley) on >= 4 correspondences; nullopt when
/// degenerate.
std::optional<Eigen::Matrix3d>
fit_homography(const std::vector<Eigen::Vector2d> &model,
               const std::vector<Eigen::Vector2d> &image);

/// Least-squares affine map (as a 3x3 with last row 0 0 1) on >= 3
/// correspondences. Far better conditioned than a 4-point homography when
/// the points are rough (a stripe's corners before the refit).
std::optional<Eigen::Matrix3d>
fit_affine(const std::vector<Eigen::Vector2d> &model,
           const std::vector<Eigen::Vector2d> &image);

/// H applied to a model point; NaN behind the horizon.
Eigen::Vector2d apply_homography(const Eigen::Matrix3d &H,
                                 const Eigen::Vector2d &p);

/// Signed area of a polygon (shoelace); < 0 means clockwise in x-right /
/// y-up coordinates, which is counter-clockwise as seen in an image.
double signed_area(const std::vector<Eigen::Vector2d> &poly);

/// Image points of the target's centre and of its x and y axes
/// `length_mm` long, through the model -> image homography of its 8
/// vertices (a drawing of the pose from one view, no calibration needed);
/// nullopt when the vertices are degenerate or an axis end lies behind
/// the horizon.
std::optional<std::array<Eigen::Vector2d, 3>>
target_axes_px(const TargetGeometry &geometry,
               const std::array<Eigen::Vector2d, TargetGeometry::kVertexCount>
                   &vertices_px,
               double length_mm);

} // namespace poscom
