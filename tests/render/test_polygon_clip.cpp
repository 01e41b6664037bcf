// The box filter's building blocks: shoelace area and rectangle clipping.
#include "poscom/core/error.h"
#include "poscom/render/image_polygon_paint.h"
#include "poscom/render/polygon_clip.h"

#include <cmath>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <random>

namespace poscom {
namespace {

using V = Eigen::Vector2d;

TEST(PolygonClip, ShoelaceAreaAndOrientation) {
  const V sq[4] = {{0, 0}, {2, 0}, {2, 3}, {0, 3}};
  EXPECT_DOUBLE_EQ(polygon_area(sq, 4), 6);
  const V rev[4] = {{0, 0}, {0, 3}, {2, 3}, {2, 0}};
  EXPECT_DOUBLE_EQ(polygon_area(rev, 4), -6);
}

TEST(PolygonClip, KnownOverlaps) {
  std::vector<V> a, b;
  const V sq[4] = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_NEAR(clipped_area(sq, 4, {1, 1, 5, 5}, a, b), 1, 1e-15);
  EXPECT_NEAR(clipped_area(sq, 4, {-1, -1, 5, 5}, a, b), 4, 1e-15);
  EXPECT_NEAR(clipped_area(sq, 4, {3, 3, 5, 5}, a, b), 0, 1e-15);
  // A diamond of area 2 cut through its centre by x >= 0.
  const V dia[4] = {{-1, 0}, {0, -1}, {1, 0}, {0, 1}};
  EXPECT_NEAR(clipped_area(dia, 4, {0, -5, 5, 5}, a, b), 1, 1e-15);
  // Either orientation gives the same area.
  const V dia_cw[4] = {{-1, 0}, {0, 1}, {1, 0}, {0, -1}};
  EXPECT_NEAR(clipped_area(dia_cw, 4, {0.5, -5, 5, 5}, a, b), 0.25, 1e-15);
}

TEST(PolygonClip, RandomQuadsMatchMonteCarlo) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<V> a, b;
  const AxisRect r{-0.3, -0.2, 0.4, 0.5};
  for (int k = 0; k < 20; ++k) {
    // A convex quad: 4 points on a circle in angular order.
    double ang[4] = {u(rng), u(rng), u(rng), u(rng)};
    std::sort(ang, ang + 4);
    V q[4];
    for (int i = 0; i < 4; ++i)
      q[i] = 0.7 * V(std::cos(M_PI * ang[i]), std::sin(M_PI * ang[i])) +
             V(0.05, 0.1);
    const double exact = clipped_area(q, 4, r, a, b);
    // Grid integration of the same area.
    const int n = 800;
    long inside = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const V p(r.x0 + (r.x1 - r.x0) * (i + 0.5) / n,
                  r.y0 + (r.y1 - r.y0) * (j + 0.5) / n);
        bool in = true;
        for (int e = 0; e < 4; ++e) {
          const V d = q[(e + 1) % 4] - q[e], w = p - q[e];
          in = in && d.x() * w.y() - d.y() * w.x() >= 0;
        }
        inside += in;
      }
    const double grid =
        double(inside) / (n * n) * (r.x1 - r.x0) * (r.y1 - r.y0);
    EXPECT_NEAR(exact, grid, 2e-3) << "quad " << k;
  }
}

TEST(PolygonPaint, CoverageSumsToPolygonArea) {
  cv::Mat img(200, 200, CV_32F, cv::Scalar(0));
  const auto poly = rotated_rectangle({100.3, 90.7}, 120.2, 37.9, 0.37);
  paint_polygon(img, poly, 1.0, PaintMode::kReplace);
  EXPECT_NEAR(cv::sum(img)[0], 120.2 * 37.9, 1e-3);
  double lo, hi;
  cv::minMaxLoc(img, &lo, &hi);
  EXPECT_GE(lo, 0);
  EXPECT_LE(hi, 1 + 1e-6);
  // Multiply mode with factor 0 darkens exactly the covered fraction.
  cv::Mat ones(200, 200, CV_32F, cv::Scalar(1));
  paint_polygon(ones, poly, 0.0, PaintMode::kMultiply);
  EXPECT_NEAR(200 * 200 - cv::sum(ones)[0], 120.2 * 37.9, 1e-3);
}

TEST(PolygonPaint, PolygonOutsideImageOrDegenerateDoesNothing) {
  cv::Mat img(50, 50, CV_32F, cv::Scalar(0.5));
  paint_polygon(img, rotated_rectangle({-100, -100}, 20, 20, 0.3), 1.0,
                PaintMode::kReplace);
  paint_polygon(img, {{1, 1}, {5, 5}}, 1.0, PaintMode::kReplace);
  EXPECT_NEAR(cv::sum(img)[0], 0.5 * 2500, 1e-6);
}

TEST(PolygonPaint, HugeCoordinatesAreClippedNonFiniteThrow) {
  cv::Mat img(50, 40, CV_32F, cv::Scalar(0));
  // Left half of the image, the polygon reaching far off it.
  paint_polygon(img, {{-1e9, -1e9}, {19.5, -1e9}, {19.5, 1e9}, {-1e9, 1e9}},
                1.0, PaintMode::kReplace);
  EXPECT_NEAR(cv::sum(img)[0], 20 * 50, 1e-6);
  EXPECT_THROW(
      paint_polygon(img, {{0, 0}, {NAN, 1}, {5, 5}}, 1.0, PaintMode::kReplace),
      Error);
}

} // namespace
} // namespace poscom
