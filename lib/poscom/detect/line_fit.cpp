#include "poscom/detect/line_fit.h"

#include "poscom/detect/order_statistic.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace poscom {
namespace {

std::optional<Line2> fit_masked(const std::vector<Eigen::Vector2d> &pts,
                                const std::vector<char> &mask) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int n = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    if (mask[i]) {
      mean += pts[i];
      ++n;
    }
  if (n < 2)
    return std::nullopt;
  mean /= n;
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < pts.size(); ++i)
    if (mask[i]) {
      const Eigen::Vector2d d = pts[i] - mean;
      C += d * d.transpose();
    }
  // Closed-form eigen decomposition of the 2x2 scatter: the major axis is
  // the line direction, the minor eigenvalue the squared residual sum.
  const double a = C(0, 0), b = C(0, 1), c = C(1, 1);
  const double half_diff = 0.5 * (a - c), root = std::hypot(half_diff, b);
  const double major = 0.5 * (a + c) + root, minor = 0.5 * (a + c) - root;
  if (!(major > 0))
    return std::nullopt;
  const double theta = 0.5 * std::atan2(2 * b, a - c);
  Line2 l;
  l.point = mean;
  l.dir = Eigen::Vector2d(std::cos(theta), std::sin(theta));
  l.normal = Eigen::Vector2d(-l.dir.y(), l.dir.x());
  l.rms_px = std::sqrt(std::max(0.0, minor) / n);
  l.inliers = n;
  return l;
}

} // namespace

std::optional<Line2> fit_line(const std::vector<Eigen::Vector2d> &pts) {
  return fit_masked(pts, std::vector<char>(pts.size(), 1));
}

std::optional<Line2> fit_line_robust(const std::vector<Eigen::Vector2d> &pts,
                                     const LineFitOptions &o,
                                     std::vector<char> *inlier) {
  std::vector<char> mask(pts.size(), 1);
  std::optional<Line2> line = fit_masked(pts, mask);
  std::vector<double> res(pts.size());
  std::vector<float> scratch;
  for (int it = 0; line && it < o.iterations; ++it) {
    for (size_t i = 0; i < pts.size(); ++i)
      res[i] = std::abs(line->distance(pts[i]));
    // The median in float: it only sets the outlier limit, and the float
    // selection is several times faster (order_statistic.h).
    scratch.assign(res.begin(), res.end());
    const int n = static_cast<int>(scratch.size());
    const double sigma = 1.4826 * kth_smallest(scratch.data(), n, n / 2);
    const double limit = std::max(o.k_sigma * sigma, o.floor_px);
    bool changed = false;
    for (size_t i = 0; i < pts.size(); ++i) {
      const char keep = res[i] <= limit;
      changed |= keep != mask[i];
      mask[i] = keep;
    }
    if (!changed)
      break;
    line = fit_masked(pts, mask);
  }
  if (inlier)
    *inlier = mask;
  return line;
}

std::optional<Eigen::Vector2d> intersect(const Line2 &a, const Line2 &b) {
  // a.point + s a.dir on b: b.normal . (a.point + s a.dir - b.point) = 0
  const double den = b.normal.dot(a.dir);
  if (std::abs(den) < 1e-6)
    return std::nullopt;
  const double s = -b.distance(a.point) / den;
  return Eigen::Vector2d(a.point + s * a.dir);
}

} // namespace poscom
