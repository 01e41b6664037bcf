#include "poscom/detect/order_statistic.h"

#include "poscom/detect/simd.h"

#include <algorithm>

namespace poscom {

// The loops are in the cloned function itself: a clone's target applies to
// its own body, not to the functions it calls.
POSCOM_SIMD_CLONES float kth_smallest(float *v, int n, int k) {
  if (n <= kRankCountMax) {
    for (int i = 0; i < n; ++i) {
      const float x = v[i];
      int less = 0, equal = 0;
      for (int j = 0; j < n; ++j) {
        less += v[j] < x;
        equal += v[j] == x;
      }
      if (less <= k && k < less + equal)
        return x;
    }
  } // falls through only with NaNs
  std::nth_element(v, v + k, v + n);
  return v[k];
}

} // namespace poscom
