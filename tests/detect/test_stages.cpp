// Stage helpers of the detector checked against their plain definitions:
// the rank-count selection must give nth_element's value for every k,
// with ties, on both sides of its size limit; the coarse search's
// vectorised flags must give the seeds of its rules applied one position at
// a time.
#include "detect_scenes.h"
#include "poscom/detect/camera_response.h"
#include "poscom/detect/coarse_search.h"
#include "poscom/detect/order_statistic.h"
#include "test_env.h"

#include <algorithm>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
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

namespace {

// The coarse search's seed rules (DetectorOptions), one position at a time.
void reference_scan_line(const std::vector<float> &v, const DetectorOptions &o,
                         float ratio_lo, float ratio_hi, int axis, int b,
                         std::vector<EdgeSeed> &seeds) {
  const int n = static_cast<int>(v.size()), p = std::max(2, o.probe_offset_px);
  const int hw = std::max(1, o.gradient_window_px / 2);
  if (n < 2 * p + 6)
    return;
  auto grad = [&](int i) {
    return i <= 0 || i >= n - 1 ? 0.f : std::abs(v[i + 1] - v[i - 1]);
  };
  auto range = [&](int i, int count) {
    const auto [lo, hi] =
        std::minmax_element(v.begin() + i, v.begin() + i + count);
    return *hi - *lo;
  };
  for (int i = std::max(p + 2, hw); i <= n - p - 3; ++i) {
    const float s1 = 0.5f * (v[i - p] + v[i - p - 1]);
    const float s2 = 0.5f * (v[i + p] + v[i + p + 1]);
    const float dark = std::min(s1, s2), bright = std::max(s1, s2);
    const float g = grad(i);
    if (!(g >= o.min_gradient && bright - dark >= float(o.min_contrast) &&
          bright < float(o.saturation_level) && dark >= ratio_lo * bright &&
          dark <= ratio_hi * bright))
      continue;
    bool is_max = true;
    for (int j = i - hw; j <= i + hw; ++j)
      if (j != i && j > 0 && j + 1 < n)
        is_max = is_max && (j < i ? grad(j) < g : grad(j) <= g);
    if (!is_max)
      continue;
    const float flat = std::max(float(o.seed_flat_floor),
                                float(o.seed_flat_fraction) * (bright - dark));
    const bool left_dark = s1 < s2;
    if (range(left_dark ? i - p - 1 : i - p - 2, left_dark ? 3 : 4) > flat ||
        range(i + p - 1, left_dark ? 4 : 3) > flat)
      continue;
    EdgeSeed s;
    s.x = axis == 0 ? i : b;
    s.y = axis == 0 ? b : i;
    s.scan_axis = axis;
    s.ratio = dark / bright;
    seeds.push_back(s);
    i += hw;
  }
}

std::vector<EdgeSeed> reference_coarse_search(const LinearImage &img,
                                              const DetectorOptions &o,
                                              double lo, double hi) {
  const float ratio_lo = float(std::max(0.0, lo - o.seed_ratio_slack));
  const float ratio_hi = float(hi + o.seed_ratio_slack);
  const int k = std::max(1, o.scan_spacing_px);
  std::vector<EdgeSeed> seeds;
  for (int y = k / 2; y < img.height; y += k) {
    std::vector<float> v(img.width);
    for (int x = 0; x < img.width; ++x)
      v[x] = img.at(x, y);
    reference_scan_line(v, o, ratio_lo, ratio_hi, 0, y, seeds);
  }
  for (int x = k / 2; x < img.width; x += k) {
    std::vector<float> v(img.height);
    for (int y = 0; y < img.height; ++y)
      v[y] = img.at(x, y);
    reference_scan_line(v, o, ratio_lo, ratio_hi, 1, x, seeds);
  }
  return seeds;
}

} // namespace

// Gradient windows 3-11 and probe offsets 2-6 cover the vectorised
// maximum test (window within the probes), its 5-wide loop and the
// one-position fallback, on the rendered cell and on a real photograph.
TEST(CoarseSearch, EqualsTheRulesAppliedOnePositionAtATime) {
  using namespace poscom::test;
  std::vector<cv::Mat> frames;
  std::mt19937_64 rng(11);
  Scene s = random_seven(test_camera(false), rng, 50, 900, 1500);
  s.conditions.read_noise_dn = 2;
  frames.push_back(render_view(s, 0).image);
  const cv::Mat photo =
      cv::imread(photo_dir() + "/building.jpg", cv::IMREAD_GRAYSCALE);
  if (!photo.empty())
    frames.push_back(photo);
  const Catalog cat = Catalog::thesis_default();
  int compared = 0;
  for (const cv::Mat &frame : frames)
    for (int window : {3, 5, 7, 11})
      for (int probe : {2, 4, 6}) {
        DetectorOptions o;
        o.gradient_window_px = window;
        o.probe_offset_px = probe;
        const auto lut = make_linear_lut(o.response, 255);
        const LinearImage img(frame, lut.data());
        DetectorStats st;
        const auto got =
            coarse_search(img, o, cat.ratio_floor(), cat.ratio_ceiling(), st);
        const auto want = reference_coarse_search(img, o, cat.ratio_floor(),
                                                  cat.ratio_ceiling());
        ASSERT_EQ(got.size(), want.size())
            << "window " << window << " probe " << probe;
        for (size_t i = 0; i < got.size(); ++i) {
          ASSERT_EQ(got[i].x, want[i].x) << i;
          ASSERT_EQ(got[i].y, want[i].y) << i;
          ASSERT_EQ(got[i].scan_axis, want[i].scan_axis) << i;
          ASSERT_EQ(got[i].ratio, want[i].ratio) << i;
        }
        compared += static_cast<int>(got.size());
      }
  printf("coarse search: %d seeds equal to the reference\n", compared);
  EXPECT_GT(compared, 1000);
  EXPECT_EQ(frames.size(), 2u) << "no photograph in " << photo_dir();
}
