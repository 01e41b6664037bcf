// Coarse search (thesis 4.3): scan every k-th row and column, keep gradient
// maxima in an N x 1 window whose side brightness ratio could be a target's.
// Rows and columns together make the seeds independent of rotation.
#pragma once

#include "poscom/core/worker_pool.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/linear_image.h"
#include "poscom/detect/noise_estimate.h"

#include <vector>

namespace poscom {

struct EdgeSeed {
  int x = 0, y = 0;
  /// Scan direction that found it: 0 = row, 1 = column.
  int scan_axis = 0;
  /// Ratio of the two probes (dark / bright).
  float ratio = 0;
};

/// Seeds in scan order (rows first). Ratios outside [ratio_lo, ratio_hi]
/// widened by options.seed_ratio_slack are dropped. With `saturated`, the
/// seeds that pass every test but have a saturated bright side go there
/// (the edges of a clipped white card); the others are the same either way.
/// With `noise`, a side counts as flat within kFlatNoiseSigmas of its noise
/// as well as within the options' limits, and the step between the sides
/// must exceed kStepNoiseSigmas. With `pool`, bands of scan lines run on
/// its threads (the same seeds in the same order).
std::vector<EdgeSeed> coarse_search(const LinearImage &img,
                                    const DetectorOptions &options,
                                    double ratio_lo, double ratio_hi,
                                    DetectorStats &stats,
                                    std::vector<EdgeSeed> *saturated = nullptr,
                                    const NoiseProfile *noise = nullptr,
                                    const WorkerPool *pool = nullptr);

/// The range of 3-4 samples of pure noise stays within 2.5 sigma on about
/// 60 % of sides: enough seeds on a noisy target (a dozen scan lines cross
/// each edge), while at 2 DN of noise the limit is still the floor's, so
/// photo texture is rejected as before.
constexpr float kFlatNoiseSigmas = 2.5f;
/// A seed's step (bright - dark probe means) must exceed this many noise
/// sigmas: the palest target under gamma 0.45 and 3 DN has 6, a noise
/// "edge" on a plain card face rarely 3.
constexpr float kStepNoiseSigmas = 3.0f;

} // namespace poscom
