#include "poscom/render/board_raster.h"

#include "poscom/core/error.h"
#include "poscom/render/corner_grid.h"
#include "poscom/render/polygon_clip.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace poscom {

namespace {

/// The printed board in board-plane mm: the card and, per square, the
/// black rectangles inside it (the square itself, or a marker's cells), so
/// a pixel footprint only clips against the few squares it overlaps.
struct BoardLayout {
  AxisRect card;
  double square = 0;
  int sx = 0, sy = 0;
  std::vector<std::vector<AxisRect>> black; // index y * sx + x
};

void add_marker_cells(BoardLayout &l, const std::vector<cv::Point3f> &c,
                      const cv::Mat &bits) {
  // Marker image: a one-cell black border around the bit grid (1 = white);
  // corner 0 is its top-left, 1 top-right, 3 bottom-left.
  const int n = bits.rows + 2;
  const Eigen::Vector2d o(c[0].x, c[0].y), ex(c[1].x - c[0].x, c[1].y - c[0].y),
      ey(c[3].x - c[0].x, c[3].y - c[0].y);
  const Eigen::Vector2d mid = o + 0.5 * (ex + ey);
  auto &cell_list =
      l.black[int(mid.y() / l.square) * l.sx + int(mid.x() / l.square)];
  for (int r = 0; r < n; ++r)
    for (int k = 0; k < n; ++k) {
      const bool border = r == 0 || k == 0 || r == n - 1 || k == n - 1;
      if (!border && bits.at<uchar>(r - 1, k - 1))
        continue;
      const Eigen::Vector2d a = o + ex * (double(k) / n) + ey * (double(r) / n);
      const Eigen::Vector2d b =
          o + ex * (double(k + 1) / n) + ey * (double(r + 1) / n);
      cell_list.push_back({std::min(a.x(), b.x()), std::min(a.y(), b.y()),
                           std::max(a.x(), b.x()), std::max(a.y(), b.y())});
    }
}

BoardLayout board_layout(const BoardSpec &spec) {
  BoardLayout l;
  l.square = spec.square_mm;
  l.sx = spec.squares_x();
  l.sy = spec.squares_y();
  l.card = {-l.square, -l.square, (l.sx + 1) * l.square, (l.sy + 1) * l.square};
  l.black.resize(size_t(l.sx) * l.sy);
  std::vector<char> white(l.black.size(), 0);
  if (spec.kind == BoardSpec::Kind::kCharuco) {
    // The layout is OpenCV's: markers sit on the white squares.
    const auto board = charuco_board(spec);
    const int bits = board->dictionary->markerSize;
    for (size_t m = 0; m < board->ids.size(); ++m) {
      const auto &c = board->objPoints[m];
      const cv::Mat b = cv::aruco::Dictionary::getBitsFromByteList(
          board->dictionary->bytesList.rowRange(board->ids[m],
                                                board->ids[m] + 1),
          bits);
      add_marker_cells(l, c, b);
      const double mx = 0.5 * (c[0].x + c[2].x), my = 0.5 * (c[0].y + c[2].y);
      white[int(my / l.square) * l.sx + int(mx / l.square)] = 1;
    }
  }
  for (int y = 0; y < l.sy; ++y)
    for (int x = 0; x < l.sx; ++x) {
      const bool is_black = spec.kind == BoardSpec::Kind::kCharuco
                                ? !white[y * l.sx + x]
                                : (x + y) % 2 == 0;
      if (is_black)
        l.black[y * l.sx + x].push_back({x * l.square, y * l.square,
                                         (x + 1) * l.square,
                                         (y + 1) * l.square});
    }
  return l;
}

/// Fraction of footprint q (area, bounding box qb) on black print.
double black_fraction(const BoardLayout &l, const Eigen::Vector2d *q,
                      double area, const AxisRect &qb,
                      std::vector<Eigen::Vector2d> &sa,
                      std::vector<Eigen::Vector2d> &sb, bool *clipped) {
  const int x0 = std::max(0, int(std::floor(qb.x0 / l.square)));
  const int x1 = std::min(l.sx - 1, int(std::floor(qb.x1 / l.square)));
  const int y0 = std::max(0, int(std::floor(qb.y0 / l.square)));
  const int y1 = std::min(l.sy - 1, int(std::floor(qb.y1 / l.square)));
  double f = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      for (const AxisRect &r : l.black[y * l.sx + x])
        if (!(qb.x1 <= r.x0 || qb.x0 >= r.x1 || qb.y1 <= r.y0 || qb.y0 >= r.y1))
          f += covered_fraction(q, 4, area, qb, r, sa, sb, clipped);
  return std::min(f, 1.0);
}

/// Pixel box that may show the card: its outline sampled (distortion bends
/// the edges), the whole image when part of it is behind the camera.
cv::Rect board_pixel_box(const Eigen::Isometry3d &T_cam_board,
                         const AxisRect &card, const PinholeCamera &cam) {
  const int kSamples = 32;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  const Eigen::Vector2d c[4] = {{card.x0, card.y0},
                                {card.x1, card.y0},
                                {card.x1, card.y1},
                                {card.x0, card.y1}};
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Vector2d p =
          c[side] + (c[(side + 1) % 4] - c[side]) * (double(k) / kSamples);
      const auto px =
          cam.project(T_cam_board * Eigen::Vector3d(p.x(), p.y(), 0));
      if (!px)
        return {0, 0, cam.width, cam.height};
      x0 = std::min(x0, px->x());
      x1 = std::max(x1, px->x());
      y0 = std::min(y0, px->y());
      y1 = std::max(y1, px->y());
    }
  const int ix0 = std::max(0, int(std::floor(x0)) - 2);
  const int iy0 = std::max(0, int(std::floor(y0)) - 2);
  const int ix1 = std::min(cam.width - 1, int(std::ceil(x1)) + 2);
  const int iy1 = std::min(cam.height - 1, int(std::ceil(y1)) + 2);
  if (ix1 < ix0 || iy1 < iy0)
    return {};
  return {ix0, iy0, ix1 - ix0 + 1, iy1 - iy0 + 1};
}

void validate_board(const RenderBoard &b) {
  const BoardSpec &s = b.spec;
  if (!(s.square_mm > 0) || s.squares_x() < 2 || s.squares_y() < 2)
    throw Error("board: spec: needs a square size and >= 2x2 squares");
  if (!(b.white_reflectance >= 0 && b.white_reflectance <= 1 &&
        b.black_reflectance >= 0 && b.black_reflectance <= 1))
    throw Error("board: reflectance: must be in [0, 1]");
  if (!b.T_world_board.matrix().allFinite())
    throw Error("board: T_world_board: must be finite");
}

} // namespace

double board_depth_mm(const RenderBoard &board, const RenderCamera &camera) {
  const Eigen::Vector3d centre(
      0.5 * board.spec.squares_x() * board.spec.square_mm,
      0.5 * board.spec.squares_y() * board.spec.square_mm, 0);
  return (camera.T_cam_world * board.T_world_board * centre).z();
}

std::vector<Eigen::Vector2d> board_corners_px(const RenderBoard &board,
                                              const RenderCamera &camera) {
  const Eigen::Isometry3d T = camera.T_cam_world * board.T_world_board;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point3f &p : board_corners_mm(board.spec)) {
    const auto px =
        camera.intrinsics.project(T * Eigen::Vector3d(p.x, p.y, p.z));
    out.push_back(px ? *px : Eigen::Vector2d(nan, nan));
  }
  return out;
}

void rasterize_board(const RenderBoard &board, const RenderCamera &camera,
                     cv::Mat &reflectance, cv::Mat &depth, RenderStats &stats) {
  validate_board(board);
  const PinholeCamera &cam = camera.intrinsics;
  const Eigen::Isometry3d T = camera.T_cam_world * board.T_world_board;
  Eigen::Matrix3d H;
  H << T.linear().col(0), T.linear().col(1), T.translation();
  if (std::abs(H.determinant()) < 1e-9 * T.translation().norm())
    return; // edge-on
  // The print faces -z (poscom/core/board.h): seen from +z only the plain back.
  const bool facing = T.inverse().translation().z() < 0;
  const BoardLayout l = board_layout(board.spec);
  const cv::Rect box = board_pixel_box(T, l.card, cam);
  if (box.empty())
    return;
  const CornerGrid grid = map_corners(cam, H.inverse(), box);
  const float white = float(board.white_reflectance),
              black = float(board.black_reflectance);
  std::vector<Eigen::Vector2d> sa, sb;
  ++stats.targets_drawn;
  for (int j = 0; j < box.height; ++j) {
    float *row = reflectance.ptr<float>(box.y + j) + box.x;
    float *zrow = depth.ptr<float>(box.y + j) + box.x;
    for (int i = 0; i < box.width; ++i) {
      const size_t k[4] = {
          size_t(j) * grid.cols + i, size_t(j) * grid.cols + i + 1,
          size_t(j + 1) * grid.cols + i + 1, size_t(j + 1) * grid.cols + i};
      if (!(grid.valid[k[0]] && grid.valid[k[1]] && grid.valid[k[2]] &&
            grid.valid[k[3]])) {
        ++stats.pixels_horizon;
        continue;
      }
      const Eigen::Vector2d q[4] = {grid.uv[k[0]], grid.uv[k[1]], grid.uv[k[2]],
                                    grid.uv[k[3]]};
      const AxisRect qb = bounding_box(q, 4);
      if (qb.x1 <= l.card.x0 || qb.x0 >= l.card.x1 || qb.y1 <= l.card.y0 ||
          qb.y0 >= l.card.y1)
        continue;
      ++stats.pixels_visited;
      const float z = 0.25f * (grid.z_mm[k[0]] + grid.z_mm[k[1]] +
                               grid.z_mm[k[2]] + grid.z_mm[k[3]]);
      if (z > zrow[i]) {
        ++stats.pixels_occluded;
        continue;
      }
      const double area = std::abs(polygon_area(q, 4));
      bool clipped = false;
      const double f_card =
          area > 0 ? covered_fraction(q, 4, area, qb, l.card, sa, sb, &clipped)
                   : 0;
      if (f_card <= 0)
        continue;
      const double f_black =
          facing ? black_fraction(l, q, area, qb, sa, sb, &clipped) : 0;
      stats.pixels_clipped += clipped;
      const double surface = white * (f_card - f_black) + black * f_black;
      row[i] = float(row[i] * (1 - f_card) + surface);
      if (f_card >= 1)
        zrow[i] = std::min(zrow[i], z);
    }
  }
}

std::vector<Eigen::Isometry3d> board_calibration_poses(const BoardSpec &spec,
                                                       int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d centre(0.5 * spec.squares_x() * spec.square_mm,
                               0.5 * spec.squares_y() * spec.square_mm, 0);
  const double deg = M_PI / 180;
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < n; ++i) {
    const double phi = i * 137.5 * deg, tilt = (25 + 7.5 * (i % 3)) * deg;
    const Eigen::Vector3d axis(std::cos(phi), std::sin(phi), 0);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        (Eigen::AngleAxisd(tilt, axis) *
         Eigen::AngleAxisd(10 * deg * std::sin(i), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    // Drawn in separate statements: as two arguments of one call their
    // order was unspecified, and gcc (y first) and clang (x first) rendered
    // different pose sets from the same seed. gcc's order is kept.
    const double jy = u(rng);
    const double jx = u(rng);
    const Eigen::Vector3d p(-120 + 80 * (i % 4) + 20 * jx,
                            -90 + 90 * ((i / 4) % 3) + 20 * jy,
                            (i / 2) % 2 ? 850 : 1150);
    T.translation() = p - T.linear() * centre;
    out.push_back(T);
  }
  return out;
}

} // namespace poscom
