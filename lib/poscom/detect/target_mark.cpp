#include "poscom/detect/target_mark.h"

#include "poscom/detect/fit_coordinates.h"
#include "poscom/detect/homography.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace poscom {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// The ring's radius, in sides of the mark.
constexpr double kRing = 0.85;

float sample_mm(const LinearImage &img, const DetectorOptions &o,
                const Eigen::Matrix3d &H, double x, double y) {
  const Eigen::Vector2d p =
      fit_to_raw(o, apply_homography(H, Eigen::Vector2d(x, y)));
  return p.allFinite() ? img.bilinear(p.x(), p.y()) : kNaN;
}

// Inside / surround of a mark-sized square centred at (cx, cy) mm: the mean
// of 3 x 3 samples over the middle half of the square (blur leaves the
// middle of a small square darkest) against the median of 8 samples on a
// ring 0.85 of a side from the centre (a median: a stripe corner or the
// card's edge may darken one or two of them under blur). NaN when any
// sample is off the image.
double contrast_at(const LinearImage &img, const DetectorOptions &o,
                   const Eigen::Matrix3d &H, double cx, double cy, double side,
                   bool light_on_dark) {
  double inside = 0;
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) {
      const float v =
          sample_mm(img, o, H, cx + 0.25 * side * i, cy + 0.25 * side * j);
      if (std::isnan(v))
        return kNaN;
      inside += v / 9.0;
    }
  std::array<float, 8> ring;
  const double r = kRing * side, d = r * std::sqrt(0.5);
  const double off[8][2] = {{r, 0}, {-r, 0}, {0, r},  {0, -r},
                            {d, d}, {-d, d}, {d, -d}, {-d, -d}};
  for (int k = 0; k < 8; ++k) {
    ring[k] = sample_mm(img, o, H, cx + off[k][0], cy + off[k][1]);
    if (std::isnan(ring[k]))
      return kNaN;
  }
  std::nth_element(ring.begin(), ring.begin() + 4, ring.end());
  const double around =
      0.5 * (ring[4] + *std::max_element(ring.begin(), ring.begin() + 4));
  if (light_on_dark)
    return inside > 0 ? around / inside : kNaN;
  return around > 0 ? inside / around : kNaN;
}

} // namespace

Eigen::Vector2d mark_reach_mm(const TargetMark &m) {
  if (!m.present())
    return Eigen::Vector2d::Zero();
  const double r = kRing * m.size_mm;
  return {std::abs(m.x_mm) + r, std::abs(m.y_mm) + r};
}

MarkReading read_mark(const LinearImage &img, const DetectorOptions &o,
                      const Eigen::Matrix3d &H, const CatalogEntry &entry) {
  MarkReading out;
  const TargetMark &m = entry.geometry.mark;
  if (!m.present())
    return out;
  const bool lod = entry.polarity == Polarity::kLightOnDark;
  out.at_model = contrast_at(img, o, H, m.x_mm, m.y_mm, m.size_mm, lod);
  out.at_turned = contrast_at(img, o, H, -m.x_mm, -m.y_mm, m.size_mm, lod);
  out.state = MarkState::kHidden;
  // NaN fails both comparisons: hidden.
  if (out.at_model < o.mark_max_ratio &&
      out.at_turned > o.mark_min_plain_ratio) {
    out.state = MarkState::kFound;
  } else if (out.at_turned < o.mark_max_ratio &&
             out.at_model > o.mark_min_plain_ratio) {
    out.state = MarkState::kFound;
    out.half_turn = true;
  }
  return out;
}

} // namespace poscom
