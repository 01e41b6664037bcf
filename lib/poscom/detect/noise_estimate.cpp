#include "poscom/detect/noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace poscom {
namespace {

// Rows sampled: 32 rows of a 1280x1024 frame are 40 k second differences
// in 1280 blocks, about 0.05 ms.
constexpr int kRows = 32;
// Second differences per block: the mean of their absolute values is the
// noise where the block is flat, more where it has edges or texture.
constexpr int kBlock = 32;
// The blocks' 20th percentile: the flat ones. On the photo backgrounds of
// the bench (read noise 2 DN) the lower quartile of all differences said
// 2.4 DN, texture leaking in; the flat blocks say 2.0.
constexpr double kBlockQuantile = 0.2;
// For Gaussian noise of sigma s a second difference has sigma s sqrt(6), and
// its absolute value the mean s sqrt(6) sqrt(2 / pi). The 20th percentile
// of 32-sample block means lies 0.84 of their spread (0.755 / sqrt(32) of
// the mean) below it.
const double kFlatBlockMean = std::sqrt(6.0) *
                              std::sqrt(2.0 / 3.14159265358979) *
                              (1 - 0.84 * 0.755 / std::sqrt(double(kBlock)));

template <typename T> double flat_block_mean_d2(const LinearImage &img) {
  std::vector<float> blocks;
  const int rows = std::min(kRows, img.height);
  for (int r = 0; r < rows; ++r) {
    const int y = static_cast<int>((r + 0.5) * img.height / rows);
    const uchar *row = img.data + static_cast<size_t>(y) * img.step;
    const auto at = [&](int x) {
      return static_cast<long>(*reinterpret_cast<const T *>(
          row + static_cast<size_t>(x) * img.pixel_step));
    };
    for (int x0 = 1; x0 + kBlock < img.width; x0 += kBlock) {
      long sum = 0;
      for (int x = x0; x < x0 + kBlock; ++x)
        sum += std::abs(at(x - 1) - 2 * at(x) + at(x + 1));
      blocks.push_back(static_cast<float>(sum) / kBlock);
    }
  }
  if (blocks.empty())
    return 0;
  const size_t q = static_cast<size_t>(kBlockQuantile * (blocks.size() - 1));
  std::nth_element(blocks.begin(), blocks.begin() + q, blocks.end());
  return blocks[q];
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
  const double m = img.is16 ? flat_block_mean_d2<uint16_t>(img)
                            : flat_block_mean_d2<uint8_t>(img);
  n.sigma_dn = static_cast<float>(m / kFlatBlockMean);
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
