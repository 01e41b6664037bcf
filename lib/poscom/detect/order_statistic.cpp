#include "poscom/detect/order_statistic.h"

#include "poscom/detect/simd.h"

#include <algorithm>

namespace poscom {
namespace {

// Number of values below x and equal to x: a branch-free, vectorised pass.
template <typename T>
void rank_of(const T *v, int n, T x, int &less, int &equal) {
  int l = 0, e = 0;
  for (int j = 0; j < n; ++j) {
    l += v[j] < x;
    e += v[j] == x;
  }
  less = l;
  equal = e;
}

template <typename T> T select(T *v, int n, int k) {
  if (n > kRankCountMax) {
    std::nth_element(v, v + k, v + n);
    return v[k];
  }
  for (int i = 0; i < n; ++i) {
    int less = 0, equal = 0;
    rank_of(v, n, v[i], less, equal);
    if (less <= k && k < less + equal)
      return v[i];
  }
  std::nth_element(v, v + k, v + n); // only with NaNs
  return v[k];
}

} // namespace

POSCOM_SIMD_CLONES float kth_smallest(float *v, int n, int k) {
  return select(v, n, k);
}

} // namespace poscom
