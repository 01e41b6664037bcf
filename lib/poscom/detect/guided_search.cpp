#include "poscom/detect/guided_search.h"

#include "poscom/detect/fit_coordinates.h"

#include <algorithm>
#include <cmath>

namespace poscom {
namespace {

// Position of the strongest step of the given polarity on scan line b
// within [lo, hi] along the axis; -1 when none reaches min_gradient.
int strongest_step(const LinearImage &img, int axis, int b, int lo, int hi,
                   bool rising, double min_gradient) {
  if (b < 0 || b >= img.size_b(axis))
    return -1;
  lo = std::max(lo, 1);
  hi = std::min(hi, img.size_a(axis) - 2);
  const std::ptrdiff_t d = img.step_a(axis);
  int best = -1;
  double best_g = min_gradient;
  for (int a = lo; a <= hi; ++a) {
    const uchar *p = img.ptr_ab(axis, a, b);
    const double g = img.at_ptr(p + d) - img.at_ptr(p - d);
    const double s = rising ? g : -g;
    if (s >= best_g) {
      best_g = s;
      best = a;
    }
  }
  return best;
}

} // namespace

void guided_edge_points(const LinearImage &img, const Eigen::Vector2d &A,
                        const Eigen::Vector2d &B, const Eigen::Vector2d &n,
                        float ratio, double search_px, const DetectorOptions &o,
                        std::vector<EdgePoint> &out) {
  // Profiles run along the image axis closest to the normal, as in the
  // fine search; lens distortion bends a short part by far less than the
  // search distance, so the raw end points give the raw line.
  const Eigen::Vector2d rA = fit_to_raw(o, A), rB = fit_to_raw(o, B);
  if (!rA.allFinite() || !rB.allFinite())
    return;
  const int axis = profile_axis(n);
  const bool rising = (axis == 0 ? n.x() : n.y()) > 0;
  const double aA = axis == 0 ? rA.x() : rA.y(),
               bA = axis == 0 ? rA.y() : rA.x();
  const double aB = axis == 0 ? rB.x() : rB.y(),
               bB = axis == 0 ? rB.y() : rB.x();
  if (std::abs(bB - bA) < 1)
    return;
  const double slope = (aB - aA) / (bB - bA);
  // Distance along the axis that is search_px across the line.
  const double reach = search_px * std::sqrt(1 + slope * slope);
  // Clamped in double before the casts: a hypothesis's homography may put
  // a part far outside the image (near its horizon).
  const double size_b = img.size_b(axis), size_a = img.size_a(axis);
  const int b0 = static_cast<int>(std::ceil(std::max(0.0, std::min(bA, bB))));
  const int b1 =
      static_cast<int>(std::floor(std::min(size_b - 1, std::max(bA, bB))));
  for (int b = b0; b <= b1; ++b) {
    const double a_line = aA + slope * (b - bA);
    const int c = strongest_step(
        img, axis, b,
        static_cast<int>(std::floor(std::max(-1.0, a_line - reach))),
        static_cast<int>(std::ceil(std::min(size_a, a_line + reach))), rising,
        o.min_gradient);
    if (c < 0)
      continue;
    EdgePoint e;
    bool r = false;
    if (!measure_edge_point(img, axis, c, b, slope, o, e, r) || r != rising ||
        std::abs(e.ratio - ratio) > o.trace_ratio_tolerance)
      continue;
    out.push_back(e);
  }
}

} // namespace poscom
