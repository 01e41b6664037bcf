// Least-squares straight lines for edge points: total least squares with
// iterated outlier rejection (fine search, thesis 4.3).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace poscom {

struct Line2 {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();   // centroid of support
  Eigen::Vector2d dir = Eigen::Vector2d::UnitX();    // unit direction
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY(); // unit, dir rotated +90
  double rms_px = 0;
  int inliers = 0;

  double distance(const Eigen::Vector2d &p) const {
    return normal.dot(p - point);
  }
  double along(const Eigen::Vector2d &p) const { return dir.dot(p - point); }
};

struct LineFitOptions {
  /// Outliers are points beyond max(k_sigma * robust sigma, floor).
  double k_sigma = 3.0;
  double floor_px = 0.25;
  int iterations = 3;
};

/// Plain total least squares; nullopt for fewer than 2 distinct points.
std::optional<Line2> fit_line(const std::vector<Eigen::Vector2d> &pts);

/// TLS, then refits without outliers. `inlier` (optional) gets the final
/// mask.
std::optional<Line2> fit_line_robust(const std::vector<Eigen::Vector2d> &pts,
                                     const LineFitOptions &options = {},
                                     std::vector<char> *inlier = nullptr);

/// Intersection; nullopt for (nearly) parallel lines.
std::optional<Eigen::Vector2d> intersect(const Line2 &a, const Line2 &b);

} // namespace poscom
