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

// Profile along the normal: 0.5 px steps, levels read this far from the
// step (beyond a blur of 0.6-1 px) and never farther, so that a margin of
// a few pixels is not crossed into the background.
constexpr double kOrientedStepPx = 0.5;
constexpr double kOrientedLevelPx = 2.5;
constexpr int kOrientedMaxSamples = 64;

// Value of the profile at offset s (linear between the samples).
float profile_at(const float *f, int n, double s0, double s) {
  const double k = (s - s0) / kOrientedStepPx;
  const int i = std::max(0, std::min(n - 2, static_cast<int>(std::floor(k))));
  const double w = std::max(0.0, std::min(1.0, k - i));
  return static_cast<float>((1 - w) * f[i] + w * f[i + 1]);
}

// One profile across the edge at q: the edge point, or false.
bool oriented_point(const LinearImage &img, const Eigen::Vector2d &q,
                    const Eigen::Vector2d &n, double search_px,
                    const DetectorOptions &o, EdgePoint &e) {
  const double s0 = -(search_px + kOrientedLevelPx + kOrientedStepPx);
  const int count = std::min(kOrientedMaxSamples,
                             1 + static_cast<int>(-2 * s0 / kOrientedStepPx));
  float f[kOrientedMaxSamples];
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d p = q + (s0 + k * kOrientedStepPx) * n;
    f[k] = img.bilinear(p.x(), p.y());
    if (std::isnan(f[k]))
      return false;
  }
  // The strongest rise (dark -> bright along n) within search_px.
  int best = -1;
  float best_g = 0;
  for (int k = 1; k + 1 < count; ++k) {
    const double s = s0 + k * kOrientedStepPx;
    if (std::abs(s) > search_px)
      continue;
    const float g = f[k + 1] - f[k - 1]; // over 1 px
    if (g > best_g) {
      best_g = g;
      best = k;
    }
  }
  // min_gradient is a difference over 2 px, as in the fine search.
  if (best < 0 || 2 * best_g < o.min_gradient)
    return false;
  const double s_best = s0 + best * kOrientedStepPx;
  const float dark = profile_at(f, count, s0, s_best - kOrientedLevelPx),
              bright = profile_at(f, count, s0, s_best + kOrientedLevelPx);
  if (!(bright > dark) || !(dark >= 0))
    return false;
  const float mid = 0.5f * (dark + bright);
  // The crossing of mid nearest the strongest step.
  const int reach = static_cast<int>(kOrientedLevelPx / kOrientedStepPx);
  for (int d = 0; d <= reach; ++d)
    for (const int k : {best - d, best + d - 1}) {
      if (k < 0 || k + 1 >= count || !(f[k] < mid && f[k + 1] >= mid))
        continue;
      const double s =
          s0 + kOrientedStepPx * (k + (mid - f[k]) / (f[k + 1] - f[k]));
      e.px = q + s * n;
      e.dark = dark;
      e.bright = bright;
      e.ratio = dark / bright;
      e.window_half_px = 0;
      return true;
    }
  return false;
}

} // namespace

void oriented_edge_points(const LinearImage &img, const Eigen::Vector2d &A,
                          const Eigen::Vector2d &B, const Eigen::Vector2d &n,
                          float ratio, double search_px, double clearance_px,
                          const DetectorOptions &o,
                          std::vector<EdgePoint> &out) {
  // A short part: lens distortion bends it by far less than a pixel, so
  // the raw end points give the raw line and the raw normal.
  const Eigen::Vector2d rA = fit_to_raw(o, A), rB = fit_to_raw(o, B);
  if (!rA.allFinite() || !rB.allFinite())
    return;
  const double len = (rB - rA).norm();
  if (!(len > 2 * clearance_px) || len > 1e4)
    return;
  const Eigen::Vector2d u = (rB - rA) / len;
  Eigen::Vector2d rn(-u.y(), u.x());
  if (rn.dot(n) < 0)
    rn = -rn;
  for (double t = clearance_px; t <= len - clearance_px; t += 1) {
    EdgePoint e;
    if (!oriented_point(img, rA + t * u, rn, search_px, o, e) ||
        std::abs(e.ratio - ratio) > o.trace_ratio_tolerance)
      continue;
    const auto fit = raw_to_fit(o, e.px);
    if (!fit)
      continue;
    e.fit = *fit;
    out.push_back(e);
  }
}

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
