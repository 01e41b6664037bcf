// Coarse search (thesis 4.3): scan every k-th row and column, keep gradient
// maxima in an N x 1 window whose side brightness ratio could be a target's.
// Rows and columns together make the seeds independent of rotation.
#pragma once

#include "poscom/detect/detector.h"
#include "poscom/detect/linear_image.h"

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
std::vector<EdgeSeed> coarse_search(const LinearImage &img,
                                    const DetectorOptions &options,
                                    double ratio_lo, double ratio_hi,
                                    DetectorStats &stats,
                                    std::vector<EdgeSeed> *saturated = nullptr);

} // namespace poscom
