// Stage helpers of the detector checked against their plain definitions:
// the rank-count selection must give nth_element's value for every k,
// with ties, on both sides of its size limit.
#include "poscom/detect/order_statistic.h"

#include <algorithm>
#include <gtest/gtest.h>
#include <random>
#include <vector>

using namespace poscom;

TEST(OrderStatistic, EqualsNthElementWithTies) {
  std::mt19937 rng(7);
  int checked = 0;
  for (int n : {1, 2, 3, 8, 41, kRankCountMax, kRankCountMax + 1, 600}) {
    for (int levels : {3, 50, 1 << 20}) { // few levels: many ties
      std::uniform_int_distribution<int> pick(0, levels - 1);
      std::vector<float> v(n);
      for (float &x : v)
        x = 0.25f + pick(rng) / float(levels);
      for (int k = 0; k < n; k += std::max(1, n / 17)) {
        std::vector<float> a = v, b = v;
        std::nth_element(b.begin(), b.begin() + k, b.end());
        ASSERT_EQ(kth_smallest(a.data(), n, k), b[k])
            << "n " << n << " levels " << levels << " k " << k;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 250); // the loops ran
}
