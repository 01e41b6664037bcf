// Exact area coverage by convex clipping: the box filter of the renderer.
// A pixel footprint (a quad) is clipped against an axis-aligned rectangle
// (Sutherland-Hodgman) and measured with the shoelace formula.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace poscom {

/// Axis-aligned rectangle [x0, x1] x [y0, y1].
struct AxisRect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Signed shoelace area (positive when counter-clockwise in x-right, y-up).
double polygon_area(const Eigen::Vector2d *pts, int n);

/// The part of the polygon (pts, n) inside `rect`, left in `a` (`b` is
/// scratch); fewer than 3 points when nothing is inside.
void clip_polygon(const Eigen::Vector2d *pts, int n, const AxisRect &rect,
                  std::vector<Eigen::Vector2d> &a,
                  std::vector<Eigen::Vector2d> &b);

/// Area of the part of the polygon (pts, n) inside `rect`, >= 0. The polygon
/// may have either orientation and need not be convex (clipping a simple
/// polygon by a convex window keeps its area right). `a`, `b` are scratch
/// buffers reused across calls so the hot loop does not allocate.
double clipped_area(const Eigen::Vector2d *pts, int n, const AxisRect &rect,
                    std::vector<Eigen::Vector2d> &a,
                    std::vector<Eigen::Vector2d> &b);

/// Fraction of the polygon inside `rect` in [0, 1]: 1 or 0 without clipping
/// when its bounding box is inside or outside. `area_abs` is |area| > 0.
double covered_fraction(const Eigen::Vector2d *pts, int n, double area_abs,
                        const AxisRect &bbox, const AxisRect &rect,
                        std::vector<Eigen::Vector2d> &a,
                        std::vector<Eigen::Vector2d> &b, bool *clipped);

/// Bounding box of a point set.
AxisRect bounding_box(const Eigen::Vector2d *pts, int n);

} // namespace poscom
