// k-th smallest value of a small array: the level-window medians of the
// fine search.
//
// std::nth_element partitions around pivots, and on noisy levels about
// every other comparison is a mispredicted branch: for the 41 side levels
// of a level window it took ~1500 cycles, a quarter of the detector's time
// on a plain cell. Counting each value's rank has no data-dependent branch
// in its inner loop and vectorises; it is O(n^2), so arrays longer than
// kRankCountMax still go to nth_element. Both give the same value.
// (For the line fit's double residuals, 25-80 of them, nth_element is
// faster: half the vector width, and fewer calls.)
#pragma once

namespace poscom {

constexpr int kRankCountMax = 64;

/// The k-th smallest (0-based) of v[0 .. n): 0 <= k < n. v may be
/// reordered. NaNs make the result unspecified, as with nth_element.
float kth_smallest(float *v, int n, int k);

} // namespace poscom
