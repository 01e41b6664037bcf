#include "poscom/core/target.h"

#include <algorithm>
#include <cmath>

namespace poscom {

std::array<Eigen::Vector2d, TargetGeometry::kVertexCount>
TargetGeometry::vertices_2d_mm() const {
  const double w = stripe_width_mm, h = stripe_length_mm / 2, g = gap_mm / 2;
  return {Eigen::Vector2d(-g - w, -h), Eigen::Vector2d(-g, -h),
          Eigen::Vector2d(-g, h),      Eigen::Vector2d(-g - w, h),
          Eigen::Vector2d(g, -h),      Eigen::Vector2d(g + w, -h),
          Eigen::Vector2d(g + w, h),   Eigen::Vector2d(g, h)};
}

std::array<Eigen::Vector3d, TargetGeometry::kVertexCount>
TargetGeometry::vertices_mm() const {
  std::array<Eigen::Vector3d, kVertexCount> out;
  const auto v2 = vertices_2d_mm();
  for (int i = 0; i < kVertexCount; ++i)
    out[i] = Eigen::Vector3d(v2[i].x(), v2[i].y(), 0.0);
  return out;
}

bool TargetGeometry::valid() const {
  auto ok = [](double v) { return std::isfinite(v) && v > 0; };
  return ok(stripe_width_mm) && ok(stripe_length_mm) && ok(gap_mm) &&
         std::isfinite(margin_mm) && margin_mm >= 0;
}

TargetMark TargetGeometry::default_mark() const {
  TargetMark m;
  m.x_mm = -gap_mm / 2 - stripe_width_mm - margin_mm / 4;
  m.y_mm = stripe_length_mm / 2 + 3 * margin_mm / 4;
  m.size_mm = 0.3 * std::min(stripe_width_mm, margin_mm);
  return m;
}

std::string TargetGeometry::mark_problem() const {
  if (!mark.present())
    return "";
  const double s = mark.size_mm / 2, clear = 0.1 * mark.size_mm;
  const double ax = std::abs(mark.x_mm), ay = std::abs(mark.y_mm);
  if (!std::isfinite(mark.x_mm) || !std::isfinite(mark.y_mm) ||
      !std::isfinite(mark.size_mm))
    return "must be finite";
  const double half_w = total_width_mm() / 2, half_l = stripe_length_mm / 2;
  if (ax + s + clear > half_w + margin_mm ||
      ay + s + clear > half_l + margin_mm)
    return "must lie on the card, clear of its edge";
  // Clear of the stripes and the gap: wholly beyond the stripes' ends or
  // wholly beside them.
  if (ay - s - clear < half_l && ax - s - clear < half_w)
    return "must lie in the margin, clear of the stripes";
  // Its half-turn image is at (-x, -y): the two squares must not overlap.
  if (ax < s + clear && ay < s + clear)
    return "must not overlap its half-turn image";
  return "";
}

TargetRegion classify_target_point(const TargetGeometry &g, double x_mm,
                                   double y_mm) {
  const double half_w = g.total_width_mm() / 2, half_l = g.stripe_length_mm / 2;
  if (std::abs(x_mm) > half_w + g.margin_mm ||
      std::abs(y_mm) > half_l + g.margin_mm)
    return TargetRegion::kOffCard;
  if (std::abs(y_mm) > half_l || std::abs(x_mm) > half_w)
    return TargetRegion::kSurround;
  if (std::abs(x_mm) < g.gap_mm / 2)
    return TargetRegion::kGap;
  return TargetRegion::kStripe;
}

} // namespace poscom
