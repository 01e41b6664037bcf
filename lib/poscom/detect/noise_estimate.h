// The frame's sensor noise, so that the coarse search's tests of "a flat
// card face" scale with it: a fixed floor of 0.02 (linear) rejected every
// seed of the palest target (ratio 0.82) under gamma 0.45 and read noise
// 3 DN, where the noise on the card is 0.023 linear.
#pragma once

#include "poscom/detect/linear_image.h"

#include <array>

namespace poscom {

/// Noise sigma in linear intensity as a function of linear level: the raw
/// noise (DN) through the slope of the camera response at that level.
struct NoiseProfile {
  /// Estimated raw noise sigma (DN of the image type).
  float sigma_dn = 0;
  /// sigma (linear) at levels k / (kBins - 1), k = 0 .. kBins - 1.
  static constexpr int kBins = 33;
  std::array<float, kBins> linear{};
  float at(float level) const {
    const float x = std::min(std::max(level, 0.0f), 1.0f) * (kBins - 1);
    return linear[static_cast<int>(x + 0.5f)];
  }
};

/// Raw noise from the second differences along a sample of rows (in the
/// flattest fifth of their blocks: robust to the edges and texture of the
/// scene), and its profile through the response table of `img`.
NoiseProfile estimate_noise(const LinearImage &img);

} // namespace poscom
