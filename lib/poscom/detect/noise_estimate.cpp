#include "poscom/detect/noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace poscom {
namespace {

// Rows sampled, every other pixel of each: 32 rows of a 1280x1024 frame
// are 20 k second differences, counted in a histogram (no sort), about
// 0.03 ms; the quartile is stable to a few per cent.
constexpr int kRows = 32;
// For Gaussian noise of sigma s, a second difference has sigma s sqrt(6)
// and its absolute value has its lower quartile at 0.3186 of that. The
// lower quartile rather than the median: edges and texture only add large
// differences, so they move it less.
constexpr double kQuartileOfAbs = 0.3186;
// Histogram bins: 1 DN wide for 8-bit data, 64 DN (a quarter of an 8-bit
// DN) for 16-bit; larger differences share the last bin.
constexpr int kBins = 1024;

template <typename T>
double lower_quartile_d2(const LinearImage &img, int shift) {
  std::vector<int> hist(kBins, 0);
  const int rows = std::min(kRows, img.height);
  long n = 0;
  for (int r = 0; r < rows; ++r) {
    const int y = static_cast<int>((r + 0.5) * img.height / rows);
    const uchar *row = img.data + static_cast<size_t>(y) * img.step;
    const auto at = [&](int x) {
      return static_cast<int>(*reinterpret_cast<const T *>(
          row + static_cast<size_t>(x) * img.pixel_step));
    };
    for (int x = 1; x + 1 < img.width; x += 2) {
      const int d = std::abs(at(x - 1) - 2 * at(x) + at(x + 1)) >> shift;
      ++hist[std::min(d, kBins - 1)];
      ++n;
    }
  }
  long seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += hist[b];
    if (4 * seen >= n)
      return static_cast<double>(b) * (1 << shift);
  }
  return static_cast<double>(kBins) * (1 << shift);
}

// Smallest raw value whose linear value reaches `level` (the table is
// non-decreasing).
int value_at_level(const float *lut, int max_value, float level) {
  return static_cast<int>(std::lower_bound(lut, lut + max_value + 1, level) -
                          lut);
}

} // namespace

NoiseProfile estimate_noise(const LinearImage &img) {
  NoiseProfile n;
  if (img.width < 3 || img.height < 1)
    return n;
  const double q = img.is16 ? lower_quartile_d2<uint16_t>(img, 6)
                            : lower_quartile_d2<uint8_t>(img, 0);
  n.sigma_dn = static_cast<float>(q / kQuartileOfAbs / std::sqrt(6.0));
  const int max_value = img.is16 ? 65535 : 255;
  const int h = img.is16 ? 64 : 1; // slope over a few DN of 8-bit scale
  for (int k = 0; k < NoiseProfile::kBins; ++k) {
    const float level = static_cast<float>(k) / (NoiseProfile::kBins - 1);
    const int v =
        std::min(value_at_level(img.lut, max_value, level), max_value);
    const int lo = std::max(0, v - h), hi = std::min(max_value, v + h);
    const float slope = hi > lo ? (img.lut[hi] - img.lut[lo]) / (hi - lo) : 0;
    n.linear[k] = n.sigma_dn * slope;
  }
  return n;
}

} // namespace poscom
