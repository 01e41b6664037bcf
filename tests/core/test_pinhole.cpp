#include "poscom/core/pinhole.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <random>

using namespace poscom;

namespace {

PinholeCamera distorted_camera() {
  PinholeCamera cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.K << 1500, 0, 641.5, 0, 1498, 509.25, 0, 0, 1;
  cam.D << -0.21, 0.09, 0.0007, -0.0004, -0.015;
  return cam;
}

} // namespace

TEST(Pinhole, ProjectMatchesOpenCV) {
  const PinholeCamera cam = distorted_camera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-350, 350), z(800, 1600);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 500; ++i)
    pts.emplace_back(u(rng), u(rng) * 0.8, z(rng));
  cv::Mat K(3, 3, CV_64F), D(1, 5, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      K.at<double>(r, c) = cam.K(r, c);
  for (int i = 0; i < 5; ++i)
    D.at<double>(i) = cam.D[i];
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, ref);
  double worst = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto px = cam.project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(px);
    worst = std::max(worst, (*px - Eigen::Vector2d(ref[i].x, ref[i].y)).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Pinhole, UndistortInvertsDistortToRendererPrecision) {
  const PinholeCamera cam = distorted_camera();
  double worst_px = 0;
  for (double x = 0; x < cam.width; x += 37)
    for (double y = 0; y < cam.height; y += 41) {
      const auto xn = cam.pixel_to_normalized({x, y});
      ASSERT_TRUE(xn) << x << "," << y;
      const auto back = cam.project({xn->x(), xn->y(), 1.0});
      ASSERT_TRUE(back);
      worst_px = std::max(worst_px, (*back - Eigen::Vector2d(x, y)).norm());
    }
  EXPECT_LT(worst_px, 1e-6);
}

TEST(Pinhole, BehindTheCameraIsNoPixel) {
  EXPECT_FALSE(distorted_camera().project({10, 10, -500}));
  EXPECT_FALSE(distorted_camera().project({10, 10, 0}));
}
