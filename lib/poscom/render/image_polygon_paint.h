// Image-space polygons (clutter, shadows, occluders) with exact per-pixel
// area coverage: clipping near the outline, a fill inside.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace poscom {

/// How a polygon changes the pixels it covers by fraction c.
enum class PaintMode {
  kReplace,  // value = value (1 - c) + factor c   (reflectance of paper)
  kMultiply, // value = value (1 - c (1 - factor)) (a shadow)
};

/// Paint a simple polygon (pixel coordinates, pixel centres at integers)
/// into a CV_32FC1 image. Throws poscom::Error on non-finite input.
void paint_polygon(cv::Mat &image, const std::vector<Eigen::Vector2d> &poly,
                   double factor, PaintMode mode);

/// Rectangle of size (length x width) px centred at `centre`, turned by
/// `angle_rad`: the shape of most clutter.
std::vector<Eigen::Vector2d> rotated_rectangle(const Eigen::Vector2d &centre,
                                               double length, double width,
                                               double angle_rad);

} // namespace poscom
