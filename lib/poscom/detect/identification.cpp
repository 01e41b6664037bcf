#include "poscom/detect/identification.h"

#include <algorithm>

namespace poscom {

double target_ratio(std::vector<float> r) {
  if (r.empty())
    return 0.0;
  const size_t mid = r.size() / 2;
  std::nth_element(r.begin(), r.begin() + mid, r.end());
  double m = r[mid];
  if (r.size() % 2 == 0) {
    const float lo = *std::max_element(r.begin(), r.begin() + mid);
    m = 0.5 * (m + lo);
  }
  return m;
}

const CatalogEntry *identify(const Catalog &catalog, double ratio) {
  return catalog.match(ratio);
}

} // namespace poscom
