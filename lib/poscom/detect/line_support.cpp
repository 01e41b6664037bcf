#include "poscom/detect/line_support.h"

#include "poscom/detect/guided_search.h"

#include <algorithm>
#include <cmath>

namespace poscom {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A part whose traced support covers less than this fraction of its usable
// length is measured by the guided search instead (guided_search.h).
constexpr double kGuidedBelowCoverage = 0.5;

// A part with less usable length than this for profiles along an image
// axis (the ends of stripes under 12 px wide seen at an angle) is measured
// by profiles along its normal (oriented_edge_points).
constexpr double kOrientedBelowPx = 6;

// Distance along the part from an end beyond which a profile of half
// window w along e_a is used. Its samples come closer to the edge v that
// crosses there by w |e_a x v|, and a point t along the part lies t |u x v|
// from it: the exact clearance. For a rectangle seen square on that is
// margin + w |e_a . u|, the rule the traced points always had; a sheared
// stripe (strong tilt) keeps that rule, which tested better than the exact
// one there (only the window's dark-side half matters), and a thin stripe
// whose profiles run along its long sides gets the exact one, which lets
// its short sides keep their few points.
double end_clearance(const Part &q, const Eigen::Vector2d &v,
                     const Eigen::Vector2d &e_a, double w, double margin) {
  const auto cross = [](const Eigen::Vector2d &a, const Eigen::Vector2d &b) {
    return std::abs(a.x() * b.y() - a.y() * b.x());
  };
  const double square = margin + w * std::abs(e_a.dot(q.u));
  const double exact =
      (margin + w * cross(e_a, v)) / std::max(0.2, cross(q.u, v));
  return std::min(square, exact);
}

// Adds p to the support of the part when it is within tol of the line and
// its profile window stays clear of the crossing edges' blur.
void add_if_on_part(const EdgePoint &p, const Part &q, double tol,
                    double margin, int axis, Support &s) {
  if (std::abs(q.n.dot(p.fit - q.A)) > tol)
    return;
  const Eigen::Vector2d e_a =
      axis == 0 ? Eigen::Vector2d::UnitX() : Eigen::Vector2d::UnitY();
  const double t = q.u.dot(p.fit - q.A);
  if (t < end_clearance(q, q.cross_a, e_a, p.window_half_px, margin) ||
      q.len - t < end_clearance(q, q.cross_b, e_a, p.window_half_px, margin))
    return;
  s.pts.push_back(p.fit);
  s.ratios.push_back(p.ratio);
  s.darks.push_back(p.dark);
  s.brights.push_back(p.bright);
  s.covered_px += 1.0 / std::max(0.3, std::abs(e_a.dot(q.n)));
}

} // namespace

void gather_part(const Part &q, float ratio, double tol,
                 const std::vector<const EdgeSegment *> &segs,
                 const LinearImage &img, const DetectorOptions &o, Support &s) {
  const double cos_par = std::cos(o.max_parallel_deg * kPi / 180);
  const double margin = o.edge_halfwidth_px + 0.5;
  // Usable length for a typical profile window along the nearest axis.
  const int near_axis = profile_axis(q.n);
  const Eigen::Vector2d e_near =
      near_axis == 0 ? Eigen::Vector2d::UnitX() : Eigen::Vector2d::UnitY();
  const double w_typical = o.edge_halfwidth_px + 3;
  const double usable = std::max(
      1.0, q.len - end_clearance(q, q.cross_a, e_near, w_typical, margin) -
               end_clearance(q, q.cross_b, e_near, w_typical, margin));
  s.usable_px += usable;
  const size_t n_before = s.pts.size();
  const double covered_before = s.covered_px;
  if (usable < kOrientedBelowPx) {
    // No profile along an axis is clear of the corners: along n instead.
    thread_local std::vector<EdgePoint> oriented;
    oriented.clear();
    oriented_edge_points(img, q.A, q.B, q.n, ratio, tol, margin, o, oriented);
    for (const EdgePoint &p : oriented)
      add_if_on_part(p, q, tol, margin, near_axis, s);
    return;
  }
  for (const EdgeSegment *segp : segs) {
    const EdgeSegment &seg = *segp;
    if (seg.line.normal.dot(q.n) < cos_par ||
        std::abs(seg.ratio - ratio) > o.trace_ratio_tolerance)
      continue;
    const Eigen::Vector2d e0 = seg.line.point + seg.t_min * seg.line.dir,
                          e1 = seg.line.point + seg.t_max * seg.line.dir;
    const double d0 = q.n.dot(e0 - q.A), d1 = q.n.dot(e1 - q.A);
    if ((d0 > tol + 1 && d1 > tol + 1) || (d0 < -tol - 1 && d1 < -tol - 1))
      continue;
    const double t0 = q.u.dot(e0 - q.A), t1 = q.u.dot(e1 - q.A);
    if (std::max(t0, t1) < 0 || std::min(t0, t1) > q.len)
      continue;
    for (const EdgePoint &p : seg.points)
      add_if_on_part(p, q, tol, margin, seg.axis, s);
  }
  if (s.covered_px - covered_before >= kGuidedBelowCoverage * usable)
    return;
  // Too little traced: measure the whole part instead.
  s.pts.resize(n_before);
  s.ratios.resize(n_before);
  s.darks.resize(n_before);
  s.brights.resize(n_before);
  s.covered_px = covered_before;
  thread_local std::vector<EdgePoint> guided;
  guided.clear();
  guided_edge_points(img, q.A, q.B, q.n, ratio, tol, o, guided);
  for (const EdgePoint &p : guided)
    add_if_on_part(p, q, tol, margin, near_axis, s);
}

} // namespace poscom
