#include "poscom/detect/coarse_search.h"

#include <algorithm>
#include <cmath>

namespace poscom {
namespace {

struct ScanLimits {
  float min_gradient, min_contrast, ratio_lo, ratio_hi, saturation;
  float flat_fraction, flat_floor;
  int half_window, probe;
};

// Range of v over [i, i + 2]: a side that is a card face is flat there.
float side_range(const std::vector<float> &v, int i) {
  const auto [lo, hi] = std::minmax({v[i], v[i + 1], v[i + 2]});
  return hi - lo;
}

// One scan line: v holds its linear values, grad the central differences.
void scan_line(const std::vector<float> &v, std::vector<float> &grad,
               const ScanLimits &lim, int axis, int b,
               std::vector<EdgeSeed> &seeds) {
  const int n = static_cast<int>(v.size());
  for (int i = 1; i + 1 < n; ++i)
    grad[i] = v[i + 1] - v[i - 1];
  const int lo = lim.probe + 1, hi = n - lim.probe - 2;
  for (int i = std::max(lo, lim.half_window); i <= hi; ++i) {
    const float g = std::abs(grad[i]);
    if (g < lim.min_gradient)
      continue;
    bool is_max = true;
    for (int j = i - lim.half_window; j <= i + lim.half_window && is_max; ++j)
      if (j != i && j > 0 && j + 1 < n)
        is_max = j < i ? std::abs(grad[j]) < g : std::abs(grad[j]) <= g;
    if (!is_max)
      continue;
    const float s1 = 0.5f * (v[i - lim.probe] + v[i - lim.probe - 1]);
    const float s2 = 0.5f * (v[i + lim.probe] + v[i + lim.probe + 1]);
    const float dark = std::min(s1, s2), bright = std::max(s1, s2);
    if (bright - dark < lim.min_contrast || bright >= lim.saturation)
      continue;
    const float ratio = dark / bright;
    if (ratio < lim.ratio_lo || ratio > lim.ratio_hi)
      continue;
    // Photo texture has gradient maxima everywhere; a target edge has flat
    // card faces on both sides. Cheap, and it removes most seeds on photos.
    const float flat =
        std::max(lim.flat_floor, lim.flat_fraction * (bright - dark));
    if (side_range(v, i - lim.probe - 1) > flat ||
        side_range(v, i + lim.probe - 1) > flat)
      continue;
    EdgeSeed s;
    s.x = axis == 0 ? i : b;
    s.y = axis == 0 ? b : i;
    s.scan_axis = axis;
    s.ratio = ratio;
    seeds.push_back(s);
    i += lim.half_window; // the next maximum is at least a window away
  }
}

} // namespace

std::vector<EdgeSeed> coarse_search(const LinearImage &img,
                                    const DetectorOptions &o, double ratio_lo,
                                    double ratio_hi, DetectorStats &stats) {
  ScanLimits lim;
  lim.min_gradient = static_cast<float>(o.min_gradient);
  lim.min_contrast = static_cast<float>(o.min_contrast);
  lim.ratio_lo =
      static_cast<float>(std::max(0.0, ratio_lo - o.seed_ratio_slack));
  lim.ratio_hi = static_cast<float>(ratio_hi + o.seed_ratio_slack);
  lim.saturation = static_cast<float>(o.saturation_level);
  lim.flat_fraction = static_cast<float>(o.seed_flat_fraction);
  lim.flat_floor = static_cast<float>(o.seed_flat_floor);
  lim.half_window = std::max(1, o.gradient_window_px / 2);
  lim.probe = std::max(2, o.probe_offset_px);
  const int k = std::max(1, o.scan_spacing_px);
  std::vector<EdgeSeed> seeds;
  std::vector<float> v, grad;
  for (int axis = 0; axis < 2; ++axis) {
    const int n = img.size_a(axis);
    v.assign(n, 0.f);
    grad.assign(n, 0.f);
    for (int b = k / 2; b < img.size_b(axis); b += k) {
      if (axis == 0) {
        for (int a = 0; a < n; ++a)
          v[a] = img.at(a, b);
      } else {
        for (int a = 0; a < n; ++a)
          v[a] = img.at(b, a);
      }
      scan_line(v, grad, lim, axis, b, seeds);
      ++stats.scan_lines;
    }
  }
  stats.seeds += static_cast<int>(seeds.size());
  return seeds;
}

} // namespace poscom
