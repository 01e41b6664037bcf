#include "poscom/detect/radial_term.h"

#include <algorithm>
#include <cmath>

namespace poscom {
namespace {

// The frame's centre in view pixels (pixel centres at integers).
Eigen::Vector2d centre_in_view(const FramePlacement &f) {
  return {0.5 * (f.width - 1) - f.origin_x, 0.5 * (f.height - 1) - f.origin_y};
}

double half_diagonal_px(const FramePlacement &f) {
  return 0.5 * std::hypot(double(f.width), double(f.height));
}

} // namespace

RadialTermLens::RadialTermLens(const FramePlacement &frame, double lambda)
    : centre_(centre_in_view(frame)),
      k_(lambda / std::pow(half_diagonal_px(frame), 2)), lambda_(lambda),
      width_(frame.width), height_(frame.height) {}

// The map must stay monotonic in the radius (d/dr of r (1 + k r^2) > 0);
// beyond that it is no lens.
std::optional<Eigen::Vector2d>
RadialTermLens::raw_to_fit(const Eigen::Vector2d &raw_px) const {
  const Eigen::Vector2d d = raw_px - centre_;
  const double r2 = d.squaredNorm();
  if (!(1 + 3 * k_ * r2 > 0.1))
    return std::nullopt;
  return centre_ + d * (1 + k_ * r2);
}

// rho (1 + a rho^2) = 1 for the raw point centre + rho (fit - centre),
// a = k |fit - centre|^2, by Newton from rho = 1 (|a| is under 0.1 for any
// lens the detector meets: a few steps).
std::optional<Eigen::Vector2d>
RadialTermLens::fit_to_raw(const Eigen::Vector2d &fit_px) const {
  const Eigen::Vector2d e = fit_px - centre_;
  const double a = k_ * e.squaredNorm();
  double rho = 1;
  for (int i = 0; i < 8; ++i) {
    const double slope = 1 + 3 * a * rho * rho;
    if (!(slope > 0.1))
      return std::nullopt;
    const double step = (rho + a * rho * rho * rho - 1) / slope;
    rho -= step;
    if (std::abs(step) < 1e-15)
      break;
  }
  if (!(std::abs(rho + a * rho * rho * rho - 1) < 1e-12))
    return std::nullopt;
  return centre_ + rho * e;
}

EdgeFitRadialProbe radial_probe(const FramePlacement &frame) {
  return {centre_in_view(frame), 1 / std::pow(half_diagonal_px(frame), 2)};
}

// Sampled along each line: the term's normal displacement g, its
// least-squares straight part a + b t removed.
double radial_term_bend_px(const std::array<std::vector<EdgeSpan>, 6> &spans,
                           const EdgeFitRadialProbe &probe, double lambda) {
  double bend = 0;
  std::vector<std::pair<double, double>> tg;
  for (const auto &line : spans) {
    if (line.empty())
      continue;
    const Eigen::Vector2d u = (line.front().B - line.front().A).normalized();
    const Eigen::Vector2d n(-u.y(), u.x()), o = line.front().A;
    tg.clear();
    for (const EdgeSpan &sp : line) {
      const double len = (sp.B - sp.A).norm();
      // The displacement is a cubic along the line: every 4 px is plenty.
      const int steps = std::max(4, static_cast<int>(len / 4));
      for (int i = 0; i <= steps; ++i) {
        const Eigen::Vector2d p = sp.A + (sp.B - sp.A) * (double(i) / steps);
        const Eigen::Vector2d d = p - probe.centre_px;
        tg.emplace_back(u.dot(p - o), probe.k * d.squaredNorm() * n.dot(d));
      }
    }
    double S = 0, St = 0, Stt = 0, Sg = 0, Sgt = 0;
    for (const auto &[t, g] : tg) {
      S += 1;
      St += t;
      Stt += t * t;
      Sg += g;
      Sgt += g * t;
    }
    const double det = S * Stt - St * St;
    if (!(det > 0))
      continue;
    const double a = (Stt * Sg - St * Sgt) / det, b = (S * Sgt - St * Sg) / det;
    for (const auto &[t, g] : tg)
      bend = std::max(bend, std::abs(lambda * (g - a - b * t)));
  }
  return bend;
}

} // namespace poscom
