// Identification (docs/detector.md, "Identification"): the brightness ratio of a
// target from all its edge points, and the catalog entry it names.
#pragma once

#include "poscom/core/catalog.h"

#include <vector>

namespace poscom {

/// Median of the per-point ratios (robust to points in a shadow boundary
/// or next to an occluder); 0 for no points.
double target_ratio(std::vector<float> point_ratios);

/// The catalog entry whose range holds the ratio, or nullptr: a target
/// that fits no range is rejected, never guessed.
const CatalogEntry *identify(const Catalog &catalog, double ratio);

} // namespace poscom
