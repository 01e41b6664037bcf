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

// 30 pairs of a 9x6 board of 40 mm squares (60 px at 1 m). Positions
// differ from the true calibration's mostly through the principal points
// (0.1 px there turns the left frame by 0.07 mrad, 0.07 mm at 1 m), which
// the corners' remaining bias (0.004 px) moves: 20 pairs gave worst 0.044
// mm on this set and 0.067 mm on the set clang used to render (see
// PoseSetIsTheSameInEveryBuild), 30 pairs 0.032 and 0.038 mm (seeds 5 and
// 11: 0.025, 0.025 mm); 40 pairs no better.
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
  EXPECT_LE(rms, 0.008);

  const PoseDiff d = compare_poses(cal.params, 3);
  const double d_rms = std::sqrt(d.ss / std::max(1, d.n));
  std::printf("[ figures  ] default cell, board vs true calibration: %d of "
              "%d poses, position difference rms %.4f mm, worst %.4f mm\n",
              d.n, d.truth_poses, d_rms, d.worst);
  EXPECT_EQ(d.n, d.truth_poses);
  EXPECT_GE(d.n, 18);
  // Issue 13 item 5.
  EXPECT_LE(d.worst, 0.05);
}

// ChArUco 9x6 squares of 50 mm, 30 mm markers: the same route. The corner
// disc must end before the markers (sqrt 2 x the 10 mm margin, 21 px) where
// the chessboard's reaches the next corners, so corners are about 2.5x less
// accurate (0.014 px against 0.0056) and poses further off: 0.043..0.087
// mm worst over pose sets 7, 8, 9 and set 7 in clang's old order (was
// 0.058..0.18 mm with the Gaussian-weighted window); 24 pairs no better.
TEST(BoardCalibration, CharucoRoute) {
  const BoardSpec spec = parse_board_spec("charuco:9x6:50:30:DICT_5X5_100");
  const auto T = board_calibration_poses(spec, 16, 7);
  CornerError vs_truth[2];
  const auto pairs = rendered_pairs(spec, T, vs_truth);
  const BoardCalibration cal =
      calibrate_boards(pairs, options_for(spec), "rendered charuco");
  const auto truth = std::static_pointer_cast<const PinholeStereoModel>(
      true_model(make_default_cell()));
  print_calibration("charuco 9x6", cal, truth->params());
  const double rms = check_rms("charuco", cal, vs_truth);
  EXPECT_GE(cal.stats.pairs_used, 14);
  EXPECT_LE(rms, 0.02);
  EXPECT_NEAR(cal.params.left.K(0, 0), 1500, 1.0);
  EXPECT_NEAR(cal.params.T.norm(), 300, 0.1);
  const PoseDiff d = compare_poses(cal.params, 1);
  std::printf("[ figures  ] charuco: default cell, position difference rms "
              "%.4f mm, worst %.4f mm (%d poses)\n",
              std::sqrt(d.ss / std::max(1, d.n)), d.worst, d.n);
  // Issue 13's 0.05 mm is not reached on every set (open).
  EXPECT_LE(d.worst, 0.1);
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
