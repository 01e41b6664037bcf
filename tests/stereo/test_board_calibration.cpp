// Board calibration (chessboard, ChArUco) on rendered stereo pairs of the
// default cell's rig (1280x1024, f ~1500 px, baseline 300 mm converging at
// 1 m; sensor read noise 1 DN, blur 0.6 px): corner noise against the
// calibration residual, and poses of the default cell located with the
// board calibration against the same frames located with the true rig.
#include "poscom/core/error.h"
#include "poscom/detect/detector.h"
#include "poscom/render/board_raster.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/board_calibration.h"
#include "poscom/stereo/locator.h"
#include "true_model.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <random>

using namespace poscom;
using poscom::test::true_model;

namespace {

constexpr double kNoiseDn = 1.0, kBlurPx = 0.6;

Scene board_scene(const BoardSpec &spec, const Eigen::Isometry3d &T,
                  uint64_t seed) {
  Scene s = make_default_cell();
  s.targets.clear();
  RenderBoard b;
  b.spec = spec;
  b.T_world_board = T; // world = left camera in the default cell
  s.boards = {b};
  s.conditions.read_noise_dn = kNoiseDn;
  s.conditions.blur_sigma_px = kBlurPx;
  s.conditions.seed = seed;
  return s;
}

struct CornerError {
  double ss = 0;
  long n = 0;
  void add(const Eigen::Vector2d &d) {
    ss += d.squaredNorm();
    ++n;
  }
  double rms() const { return n ? std::sqrt(ss / double(n)) : 0; }
};

/// Renders and detects every pair; adds each detected corner's distance
/// from its true projection to `vs_truth` of its view.
std::vector<BoardPair> rendered_pairs(const BoardSpec &spec,
                                      const std::vector<Eigen::Isometry3d> &T,
                                      CornerError *vs_truth) {
  std::vector<BoardPair> pairs;
  for (size_t i = 0; i < T.size(); ++i) {
    const Scene s = board_scene(spec, T[i], 500 + i);
    BoardPair p;
    p.name = "pair " + std::to_string(i);
    for (int v = 0; v < 2; ++v) {
      p.view[v] = detect_board(render_view(s, v).image, spec);
      const auto truth = board_corners_px(s.boards[0], s.cameras[v]);
      for (size_t k = 0; k < p.view[v].ids.size(); ++k)
        vs_truth[v].add(Eigen::Vector2d(p.view[v].px[k].x, p.view[v].px[k].y) -
                        truth[size_t(p.view[v].ids[k])]);
    }
    pairs.push_back(p);
  }
  return pairs;
}

/// Corner noise alone (no detector bias): the same pose rendered with two
/// noise seeds, the difference of the detections / sqrt 2.
double two_seed_noise_px(const BoardSpec &spec,
                         const std::vector<Eigen::Isometry3d> &T, int count) {
  CornerError e;
  for (int i = 0; i < count; ++i)
    for (int v = 0; v < 2; ++v) {
      const BoardDetection a = detect_board(
          render_view(board_scene(spec, T[size_t(i)], 900 + i), v).image, spec);
      const BoardDetection b = detect_board(
          render_view(board_scene(spec, T[size_t(i)], 950 + i), v).image, spec);
      for (size_t k = 0; k < a.ids.size(); ++k)
        for (size_t m = 0; m < b.ids.size(); ++m)
          if (a.ids[k] == b.ids[m])
            e.add(
                Eigen::Vector2d(a.px[k].x - b.px[m].x, a.px[k].y - b.px[m].y) /
                std::sqrt(2.0));
    }
  return e.rms();
}

FramePoses locate_with(const std::shared_ptr<const PinholeStereoModel> &m,
                       const cv::Mat image[2]) {
  ViewDetections d[2];
  for (int v = 0; v < 2; ++v) {
    DetectorOptions o;
    o.camera = m->camera(v);
    d[v] = Detector(Catalog::thesis_default(), o).detect(image[v]);
  }
  LocatorOptions lo;
  lo.reference = "left-camera";
  return Locator(m, Catalog::thesis_default(), lo).locate(d[0], d[1]);
}

struct PoseDiff {
  double ss = 0, worst = 0;
  int n = 0, truth_poses = 0;
};

/// Default-cell frames located with `cal` and with the true rig.
PoseDiff compare_poses(const PinholeStereo &cal, int frames) {
  const Scene base = make_default_cell();
  const auto truth =
      std::static_pointer_cast<const PinholeStereoModel>(true_model(base));
  const auto board = std::make_shared<PinholeStereoModel>(cal);
  PoseDiff d;
  for (int f = 0; f < frames; ++f) {
    Scene s = cell_at_frame(base, f * 11);
    s.conditions.read_noise_dn = kNoiseDn;
    // Rendered once for both calibrations (a render is 2-3 s under ASan).
    const cv::Mat image[2] = {render_view(s, 0).image, render_view(s, 1).image};
    const FramePoses a = locate_with(truth, image),
                     b = locate_with(board, image);
    d.truth_poses += int(a.targets.size());
    for (const auto &pa : a.targets)
      for (const auto &pb : b.targets)
        if (pa.id == pb.id) {
          const double e = (pa.position_mm() - pb.position_mm()).norm();
          d.ss += e * e;
          d.worst = std::max(d.worst, e);
          ++d.n;
        }
  }
  return d;
}

void print_calibration(const char *what, const BoardCalibration &c,
                       const PinholeStereo &t) {
  std::printf("[ figures  ] %s: %d of %d pairs, %d corners in both views; "
              "rms %.4f / %.4f px (stereoCalibrate %.4f); fx %.3f / %.3f "
              "(true %.1f / %.1f), |T| %.3f mm (true %.3f)\n",
              what, c.stats.pairs_used, c.stats.pairs_given, c.report.points,
              c.report.cameras[0].rms_px, c.report.cameras[1].rms_px,
              c.stats.stereo_rms_px, c.params.left.K(0, 0),
              c.params.right.K(0, 0), t.left.K(0, 0), t.right.K(0, 0),
              c.params.T.norm(), t.T.norm());
}

BoardCalibrationOptions options_for(const BoardSpec &spec) {
  BoardCalibrationOptions o;
  o.board = spec;
  o.image_width = 1280;
  o.image_height = 1024;
  return o;
}

/// Per camera: the calibration RMS within 1.2x of the corner error the
/// calibration sees (the detector's whole error against the true corners:
/// sensor noise and the corner finder's bias, which differs from corner to
/// corner). Returns the larger RMS.
double check_rms(const char *what, const BoardCalibration &cal,
                 const CornerError *vs_truth) {
  double worst = 0;
  for (int v = 0; v < 2; ++v) {
    const double rms = cal.report.cameras[v].rms_px, e = vs_truth[v].rms();
    std::printf("[ figures  ] %s camera %d: corner error vs truth %.4f px, "
                "calibration rms %.4f px = %.2fx\n",
                what, v + 1, e, rms, rms / e);
    EXPECT_LE(rms, 1.2 * e) << what << " camera " << v + 1;
    worst = std::max(worst, rms);
  }
  return worst;
}

} // namespace

// 30 pairs of a 9x6 board of 40 mm squares (60 px at 1 m). The residual
// is 1.12x the sensor noise alone (pose sets 5, 11, 12: 1.09x, 1.04x,
// 1.09x; 1.51x before the corners were put on their grid lines). Positions
// differ from the true calibration's mostly through the principal points
// (0.1 px there turns the left frame by 0.07 mrad, 0.07 mm at 1 m): worst
// 0.0066 mm on this set, 0.0064, 0.011, 0.028 mm on sets 5, 11, 12 (0.025
// to 0.038 mm before).
TEST(BoardCalibration, ChessboardResidualAtCornerNoiseAndPoses) {
  const BoardSpec spec = parse_board_spec("chessboard:9x6:40");
  const auto T = board_calibration_poses(spec, 30, 3);
  CornerError vs_truth[2];
  const auto pairs = rendered_pairs(spec, T, vs_truth);
  const double noise = two_seed_noise_px(spec, T, 4);
  const BoardCalibration cal =
      calibrate_boards(pairs, options_for(spec), "rendered chessboard");
  const auto truth = std::static_pointer_cast<const PinholeStereoModel>(
      true_model(make_default_cell()));
  print_calibration("chessboard 9x6", cal, truth->params());
  const double rms = check_rms("chessboard", cal, vs_truth);
  std::printf("[ figures  ] chessboard: of the corner error, sensor noise "
              "(two seeds) %.4f px; calibration rms %.4f px = %.2fx the noise "
              "alone (vector rms)\n",
              noise, rms, rms / noise);
  EXPECT_EQ(cal.stats.pairs_used, 30);
  EXPECT_LE(rms, 0.0055);
  // Issue 13 item 5: the residual within 1.2x of the pixel noise.
  EXPECT_LE(rms, 1.2 * noise);

  const PoseDiff d = compare_poses(cal.params, 3);
  const double d_rms = std::sqrt(d.ss / std::max(1, d.n));
  std::printf("[ figures  ] default cell, board vs true calibration: %d of "
              "%d poses, position difference rms %.4f mm, worst %.4f mm\n",
              d.n, d.truth_poses, d_rms, d.worst);
  EXPECT_EQ(d.n, d.truth_poses);
  EXPECT_GE(d.n, 18);
  // Issue 13 item 5 asks 0.05 mm.
  EXPECT_LE(d.worst, 0.02);
}

// ChArUco 9x6 squares of 50 mm, 30 mm markers: the same route. Along its
// grid lines the print is clear for the 10 mm margin before the markers
// (15 px), room for the lines' band, so the corners are as accurate as the
// chessboard's (0.0036 px against the truth; 0.014 px with the corner disc
// alone, which must end before the markers). Poses: worst 0.033 mm on this
// set, 0.010, 0.011, 0.018 mm on sets 8, 9, 11 (0.043..0.087 mm before).
TEST(BoardCalibration, CharucoRoute) {
  const BoardSpec spec = parse_board_spec("charuco:9x6:50:30:DICT_5X5_100");
  const auto T = board_calibration_poses(spec, 16, 7);
  CornerError vs_truth[2];
  const auto pairs = rendered_pairs(spec, T, vs_truth);
  const double noise = two_seed_noise_px(spec, T, 3);
  const BoardCalibration cal =
      calibrate_boards(pairs, options_for(spec), "rendered charuco");
  const auto truth = std::static_pointer_cast<const PinholeStereoModel>(
      true_model(make_default_cell()));
  print_calibration("charuco 9x6", cal, truth->params());
  // Every corner has room for the lines' band between the markers here.
  int kept = 0, refined = 0;
  for (const auto &p : pairs)
    for (int v = 0; v < 2; ++v) {
      kept += p.view[v].lines.kept;
      refined += p.view[v].lines.refined;
    }
  std::printf("[ figures  ] charuco: %d corners on their grid lines, %d "
              "kept\n",
              refined, kept);
  EXPECT_LE(kept, refined / 100);
  const double rms = check_rms("charuco", cal, vs_truth);
  std::printf("[ figures  ] charuco: sensor noise (two seeds) %.4f px; "
              "calibration rms %.4f px = %.2fx\n",
              noise, rms, rms / noise);
  EXPECT_GE(cal.stats.pairs_used, 14);
  EXPECT_LE(rms, 0.005);
  EXPECT_LE(rms, 1.2 * noise);
  EXPECT_NEAR(cal.params.left.K(0, 0), 1500, 1.0);
  EXPECT_NEAR(cal.params.T.norm(), 300, 0.1);
  const PoseDiff d = compare_poses(cal.params, 1);
  std::printf("[ figures  ] charuco: default cell, position difference rms "
              "%.4f mm, worst %.4f mm (%d poses)\n",
              std::sqrt(d.ss / std::max(1, d.n)), d.worst, d.n);
  // Issue 13 item 5.
  EXPECT_LE(d.worst, 0.05);
}

TEST(BoardCalibration, BadBoardStrings) {
  for (const char *bad :
       {"", "chessboard", "chessboard:9x6", "chessboard:9x:40",
        "chessboard:9x6:-4", "chessboard:6x6:40", "chessboard:9x6:40:3",
        "charuco:5x4:40:30", "charuco:5x4:40:50:DICT_5X5_100",
        "charuco:5x4:40:30:DICT_9X9_1", "charuco:30x30:40:30:DICT_4X4_50",
        "circles:4x11:20", "chessboard:1x6:40", "chessboard:9x6:nan"}) {
    try {
      parse_board_spec(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error &e) {
      EXPECT_EQ(std::string(e.what()).rfind("board: '", 0), 0u) << e.what();
    }
  }
}

TEST(BoardCalibration, NoBoardAndTooFewPairs) {
  const BoardSpec spec = parse_board_spec("chessboard:9x6:40");
  // A blank image, and a board of another size: nothing found.
  const cv::Mat blank(256, 320, CV_8UC1, cv::Scalar(90));
  EXPECT_FALSE(detect_board(blank, spec).found);
  const Scene other = board_scene(parse_board_spec("chessboard:7x5:40"),
                                  board_calibration_poses(spec, 1, 1)[0], 1);
  EXPECT_FALSE(detect_board(render_view(other, 0).image, spec).found);
  EXPECT_FALSE(
      detect_board(blank, parse_board_spec("charuco:5x4:40:30:DICT_5X5_100"))
          .found);

  CornerError e[2];
  auto pairs = rendered_pairs(spec, board_calibration_poses(spec, 4, 2), e);
  try {
    calibrate_boards(pairs, options_for(spec), "four pairs");
    ADD_FAILURE() << "calibrated from 4 pairs";
  } catch (const Error &err) {
    EXPECT_NE(std::string(err.what()).find("need at least 5"),
              std::string::npos)
        << err.what();
  }
  // Boards found in the left images only.
  for (auto &p : pairs)
    p.view[1] = BoardDetection{};
  auto o = options_for(spec);
  o.min_pairs = 3;
  try {
    calibrate_boards(pairs, o, "left only");
    ADD_FAILURE() << "calibrated without right views";
  } catch (const Error &err) {
    EXPECT_NE(std::string(err.what()).find("camera 2"), std::string::npos)
        << err.what();
  }
}

// The pose sets are rendered from a seed: the same poses whatever the
// compiler. Its two jitters were once drawn as two arguments of one call,
// whose order C++ leaves open; gcc and clang then rendered different sets
// from one seed (20 pairs: 0.017 against 0.105 mm worst).
TEST(BoardCalibration, PoseSetIsTheSameInEveryBuild) {
  const auto T =
      board_calibration_poses(parse_board_spec("chessboard:9x6:40"), 2, 3);
  // gcc's order of old, the one the figures in this file were measured on.
  EXPECT_NEAR(T[0].translation().x(), -306.402038301, 1e-6);
  EXPECT_NEAR(T[0].translation().y(), -234.054094967, 1e-6);
  EXPECT_NEAR(T[1].translation().x(), -188.823358606, 1e-6);
  EXPECT_NEAR(T[1].translation().y(), -244.790693182, 1e-6);
}

namespace {

/// Each detected corner's error against its true projection, per corner id
/// (NaN where not detected), for one noise-free view of the board at T.
std::vector<Eigen::Vector2d> corner_errors(const BoardSpec &spec,
                                           const Eigen::Isometry3d &T,
                                           double blur_px,
                                           BoardDetection *out = nullptr) {
  Scene s = board_scene(spec, T, 1);
  s.conditions.read_noise_dn = 0;
  s.conditions.blur_sigma_px = blur_px;
  // 16 bits: rounding to 8 bits is the same in every row along a line
  // square to the grid, so it does not average out (noise-free 8-bit
  // renders: up to 0.007 px at a corner); a camera's noise dithers it.
  s.conditions.bit_depth = 16;
  const BoardDetection d = detect_board(render_view(s, 0).image, spec);
  const auto truth = board_corners_px(s.boards[0], s.cameras[0]);
  std::vector<Eigen::Vector2d> e(truth.size(),
                                 Eigen::Vector2d::Constant(std::nan("")));
  for (size_t k = 0; k < d.ids.size(); ++k)
    e[size_t(d.ids[k])] =
        Eigen::Vector2d(d.px[k].x, d.px[k].y) - truth[size_t(d.ids[k])];
  if (out)
    *out = d;
  return e;
}

} // namespace

// A board almost square to the pixel grid (pose 3 of the set: its edges
// within 2 deg of the rows and columns) moved across one pixel in steps of
// 0.2 px. The first stage's gradient-squared corner alone moves with the
// sub-pixel phase by up to 0.017 px at one corner; on the grid lines the
// worst corner moves by 0.0043 px (the band's taper reaches into the
// profile: with 3 px of full weight 0.0005 px, but 1.4x the noise).
TEST(BoardCalibration, GridLineCornersDoNotLockToThePixelGrid) {
  const BoardSpec spec = parse_board_spec("chessboard:9x6:40");
  const Eigen::Isometry3d T0 = board_calibration_poses(spec, 30, 3)[3];
  const double z_mm = (T0 * Eigen::Vector3d(180, 100, 0)).z();
  std::vector<Eigen::Vector2d> lo(size_t(spec.corner_count()),
                                  Eigen::Vector2d::Constant(1e9)),
      hi(lo.size(), Eigen::Vector2d::Constant(-1e9));
  for (int step = 0; step < 6; ++step) {
    Eigen::Isometry3d T = T0;
    // 0.2 px along the image's x at the board's depth (f 1500 px).
    T.pretranslate(Eigen::Vector3d(0.2 * step * z_mm / 1500, 0, 0));
    BoardDetection d;
    const auto e = corner_errors(spec, T, kBlurPx, &d);
    EXPECT_EQ(d.lines.refined, spec.corner_count()) << "step " << step;
    for (size_t k = 0; k < e.size(); ++k) {
      ASSERT_TRUE(e[k].allFinite()) << "corner " << k << " step " << step;
      lo[k] = lo[k].cwiseMin(e[k]);
      hi[k] = hi[k].cwiseMax(e[k]);
    }
  }
  double worst = 0;
  for (size_t k = 0; k < lo.size(); ++k) {
    worst = std::max(worst, (hi[k] - lo[k]).maxCoeff());
  }
  std::printf("[ figures  ] grid lines: worst corner's error range over a "
              "pixel of shift %.4f px\n",
              worst);
  EXPECT_LE(worst, 0.005);
}

// Ids the grid does not have, or has twice, keep their corners where they
// are (and never index outside it); the other corners still move onto
// their lines (the bad ones are inside rows 2-3, so every other corner keeps
// a neighbour each way). The starts: a rendered board's corners moved by
// (0.3, -0.2) px.
TEST(BoardCalibration, GridLinesKeepCornersOfBadIds) {
  const BoardSpec spec = parse_board_spec("chessboard:9x6:40");
  Scene s =
      board_scene(spec, board_calibration_poses(spec, 30, 3)[3], /*seed=*/1);
  s.conditions.read_noise_dn = 0;
  const cv::Mat image = render_view(s, 0).image;
  const BoardDetection d = detect_board(image, spec);
  ASSERT_EQ(int(d.px.size()), spec.corner_count());
  std::vector<cv::Point2f> start = d.px;
  for (cv::Point2f &p : start)
    p += cv::Point2f(0.3f, -0.2f);
  std::vector<int> ids = d.ids;
  ids[20] = ids[21];    // twice: neither is known
  ids[30] = 54;         // past the grid
  ids[31] = -3;         // negative
  ids[24] = 2000000000; // far past it
  std::vector<cv::Point2f> px = start;
  const GridLineStats st = refine_on_grid_lines(image, 9, 6, ids, px);
  EXPECT_EQ(st.kept, 5);
  EXPECT_EQ(st.refined, spec.corner_count() - 5);
  for (size_t k = 0; k < px.size(); ++k) {
    const bool bad = k == 20 || k == 21 || k == 30 || k == 31 || k == 24;
    if (bad)
      EXPECT_EQ(px[k], start[k]) << "corner " << k;
    else
      EXPECT_LT(cv::norm(px[k] - d.px[k]), 0.01) << "corner " << k;
  }
  // Nothing to refine: a grid of no rows, starts at infinity.
  EXPECT_EQ(refine_on_grid_lines(image, 9, 0, d.ids, px).refined, 0);
  std::vector<cv::Point2f> far = d.px;
  far[0] = {INFINITY, 5};
  EXPECT_EQ(refine_on_grid_lines(image, 9, 6, d.ids, far).kept, 3);
}

// The lines' band follows the edges' blur, measured from their gradient
// profiles: noise-free renders at blur 0, 0.6 and 1.5 px (two poses, and
// the second turned by 30 deg in its plane) give blur 0.000, 0.59, 1.50 px
// and corners 0.0001, 0.0012, 0.0012 px rms off the truth (the first stage
// alone, 8 poses: 0.005, 0.005, 0.004 px).
TEST(BoardCalibration, GridLinesMeasureTheBlur) {
  const BoardSpec spec = parse_board_spec("chessboard:9x6:40");
  const auto T = board_calibration_poses(spec, 30, 3);
  const Eigen::Vector3d centre(200, 140, 0);
  const Eigen::Isometry3d turned =
      T[3] * Eigen::Translation3d(centre) *
      Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()) *
      Eigen::Translation3d(-centre);
  for (double blur : {0.0, 0.6, 1.5}) {
    CornerError err;
    for (int i : {0, 3, 30}) {
      BoardDetection d;
      for (const Eigen::Vector2d &e :
           corner_errors(spec, i == 30 ? turned : T[size_t(i)], blur, &d))
        err.add(e);
      std::printf("[ figures  ] blur %.1f px, pose %d: measured blur %.3f px, "
                  "band %.2f px, %d corners on their lines, %d kept\n",
                  blur, i, d.lines.blur_px, d.lines.band_px, d.lines.refined,
                  d.lines.kept);
      EXPECT_NEAR(d.lines.blur_px, blur, 0.06);
      EXPECT_EQ(d.lines.refined, spec.corner_count());
    }
    std::printf("[ figures  ] blur %.1f px: corners %.4f px rms off the "
                "truth\n",
                blur, err.rms());
    EXPECT_LE(err.rms(), 0.002) << "blur " << blur;
  }
}
