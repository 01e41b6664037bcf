// Calibration boards in the renderer: square edges exactly where projection
// puts them, corner truth equal to cv::projectPoints, OpenCV's ChArUco
// layout (every marker found with its id), a plain back side.
#include "render_test_util.h"

#include "poscom/render/board_raster.h"

#include <gtest/gtest.h>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cstdio>

namespace poscom {
namespace {

using test::clean_conditions;
using test::deg;
using test::test_camera;

Scene board_scene(const std::string &spec, double k1,
                  const Eigen::Isometry3d &T_cam_board) {
  Scene s;
  s.cameras = {test_camera(k1)};
  RenderBoard b;
  b.spec = parse_board_spec(spec);
  b.T_world_board = T_cam_board;
  s.boards = {b};
  s.conditions = clean_conditions();
  return s;
}

/// A board of `spec` centred at `p_mm`, tilted about camera x and y.
Eigen::Isometry3d centred(const std::string &spec, const Eigen::Vector3d &p_mm,
                          double tilt_x_deg, double tilt_y_deg) {
  const BoardSpec b = parse_board_spec(spec);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(deg(tilt_y_deg), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(deg(tilt_x_deg), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  const Eigen::Vector3d c(0.5 * b.squares_x() * b.square_mm,
                          0.5 * b.squares_y() * b.square_mm, 0);
  T.translation() = p_mm - T.linear() * c;
  return T;
}

Eigen::Vector2d project(const Scene &s, const Eigen::Vector2d &p) {
  return *s.cameras[0].intrinsics.project(s.boards[0].T_world_board *
                                          Eigen::Vector3d(p.x(), p.y(), 0));
}

/// Column where the projected board line x = x_mm crosses image row `row`
/// (bisection on the board y between y0 and y1).
double crossing(const Scene &s, double x_mm, double y0, double y1, int row) {
  auto f = [&](double y) { return project(s, {x_mm, y}).y() - row; };
  double a = y0, b = y1;
  const bool fa_neg = f(a) < 0;
  for (int it = 0; it < 200 && b - a > 1e-12; ++it) {
    const double m = 0.5 * (a + b);
    ((f(m) < 0) == fa_neg ? a : b) = m;
  }
  return project(s, {x_mm, 0.5 * (a + b)}).x();
}

// Every vertical square edge inside the chessboard, by rows: the integral
// of the normalised step across the edge is the edge's position.
TEST(BoardRender, ChessboardEdgesWithin5mpx) {
  for (const double k1 : {0.0, -0.2}) {
    const std::string spec = "chessboard:9x6:40";
    const Scene s =
        board_scene(spec, k1, centred(spec, {40, -30, 1000}, 12, -18));
    const RenderedView v = render_view(s, 0);
    const BoardSpec &b = s.boards[0].spec;
    const double white = s.boards[0].white_reflectance,
                 black = s.boards[0].black_reflectance, q = b.square_mm;
    double worst = 0, ss = 0;
    int lines = 0;
    for (int k = 1; k < b.squares_x(); ++k)
      for (int j = 0; j < b.squares_y(); ++j) {
        const double x = k * q, y0 = (j + 0.15) * q, y1 = (j + 0.85) * q;
        const bool bright_first = (k - 1 + j) % 2 != 0;
        const double ra = project(s, {x, y0}).y(), rb = project(s, {x, y1}).y();
        for (int row = int(std::ceil(std::min(ra, rb)));
             row <= int(std::floor(std::max(ra, rb))); ++row) {
          const double truth = crossing(s, x, y0, y1, row);
          const int a = int(std::lround(truth)) - 12;
          double sum = 0;
          for (int i = a; i <= a + 24; ++i) {
            const double n =
                (v.linear.at<float>(row, i) - black) / (white - black);
            sum += bright_first ? n : 1 - n;
          }
          const double err = (a - 0.5 + sum) - truth;
          worst = std::max(worst, std::abs(err));
          ss += err * err;
          ++lines;
        }
      }
    std::printf("[board edges k1 %.1f] %d lines, rms %.6f max %.6f px\n", k1,
                lines, std::sqrt(ss / std::max(1, lines)), worst);
    EXPECT_GT(lines, 1000);
    EXPECT_LE(worst, 0.005);
  }
}

TEST(BoardRender, CornerTruthMatchesCvProjectPoints) {
  for (const char *spec :
       {"chessboard:9x6:40", "charuco:9x6:50:30:DICT_5X5_100"}) {
    Scene s = board_scene(spec, -0.2, centred(spec, {-60, 40, 950}, -20, 30));
    s.cameras[0].intrinsics.D << -0.2, 0.05, 0.001, -0.0015, 0.01;
    const auto truth = board_corners_px(s.boards[0], s.cameras[0]);
    const auto obj = board_corners_mm(s.boards[0].spec);
    ASSERT_EQ(truth.size(), obj.size());
    cv::Mat K, D, R, rvec, tvec;
    cv::eigen2cv(s.cameras[0].intrinsics.K, K);
    cv::eigen2cv(Eigen::Matrix<double, 5, 1>(s.cameras[0].intrinsics.D), D);
    const Eigen::Isometry3d &T = s.boards[0].T_world_board;
    cv::eigen2cv(Eigen::Matrix3d(T.linear()), R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(Eigen::Vector3d(T.translation()), tvec);
    std::vector<cv::Point2d> img;
    std::vector<cv::Point3d> obj_d(obj.begin(), obj.end());
    cv::projectPoints(obj_d, rvec, tvec, K, D, img);
    double worst = 0;
    for (size_t k = 0; k < img.size(); ++k)
      worst = std::max(worst,
                       (truth[k] - Eigen::Vector2d(img[k].x, img[k].y)).norm());
    EXPECT_LE(worst, 1e-6) << spec;
  }
}

TEST(BoardRender, CharucoLayoutIsOpenCvs) {
  const std::string spec = "charuco:9x6:50:30:DICT_5X5_100";
  Scene s = board_scene(spec, 0, centred(spec, {0, 0, 1000}, 15, -20));
  s.conditions.bit_depth = 8;
  const cv::Mat img = render_view(s, 0).image;
  const auto board = charuco_board(s.boards[0].spec);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(img, board->dictionary, corners, ids);
  std::sort(ids.begin(), ids.end());
  std::vector<int> want = board->ids;
  std::sort(want.begin(), want.end());
  EXPECT_EQ(ids, want);
  std::vector<cv::Point2f> cc;
  std::vector<int> cids;
  cv::aruco::interpolateCornersCharuco(corners, ids, img, board, cc, cids);
  EXPECT_EQ(int(cids.size()), s.boards[0].spec.corner_count());
}

TEST(BoardRender, BackIsPlainCard) {
  const std::string spec = "chessboard:9x6:40";
  Eigen::Isometry3d T = centred(spec, {0, 0, 1000}, 0, 0);
  // Half a turn about the board's own y axis: the print faces away.
  const Eigen::Vector3d c = T * Eigen::Vector3d(200, 140, 0);
  T.linear() = T.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY());
  T.translation() = c - T.linear() * Eigen::Vector3d(200, 140, 0);
  const Scene s = board_scene(spec, 0, T);
  const RenderedView v = render_view(s, 0);
  const auto px = *s.cameras[0].intrinsics.project(c);
  const cv::Rect inner(int(px.x()) - 100, int(px.y()) - 100, 200, 200);
  double lo, hi;
  cv::minMaxLoc(v.linear(inner), &lo, &hi);
  EXPECT_NEAR(lo, s.boards[0].white_reflectance, 1e-4);
  EXPECT_NEAR(hi, s.boards[0].white_reflectance, 1e-4);
}

} // namespace
} // namespace poscom
