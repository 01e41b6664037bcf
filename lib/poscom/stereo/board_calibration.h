// Stereo calibration of the pinhole model from images of a chessboard or a
// ChArUco board (poscom/core/board.h), for rigs without measured target
// positions. Stages: detect_board() per image (cv::findChessboardCornersSB,
// or cv::aruco markers + interpolateCornersCharuco; the corners put on
// their grid lines, board_grid_lines.h), cv::calibrateCamera
// per camera, cv::stereoCalibrate from those intrinsics, then every
// board's pose refined on both views so that the report (same as
// calibrate_pinhole's) holds the stereo-consistent residuals.
#pragma once

#include "poscom/core/board.h"
#include "poscom/stereo/board_grid_lines.h"
#include "poscom/stereo/calibration_report.h"
#include "poscom/stereo/correspondences.h"
#include "poscom/stereo/pinhole_model.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace poscom {

/// The corners of one board found in one image.
struct BoardDetection {
  bool found = false;
  std::vector<int> ids; ///< index into board_corners_mm()
  std::vector<cv::Point2f> px;
  /// The last sub-pixel stage: corners on their grid lines, the edges' blur.
  GridLineStats lines;
};

struct BoardCalibrationOptions {
  BoardSpec board;
  /// Image size of both cameras (px); required.
  int image_width = 0;
  int image_height = 0;
  /// Pairs with the board in both views: fewer leave the focal length and
  /// the distortion poorly determined (each view fixes only 2 constraints
  /// on K).
  int min_pairs = 5;
  /// Corners a partial ChArUco view needs to be used (of one image, and in
  /// common between the two of a pair).
  int min_corners = 8;
  /// Fit k3 as well as k1 k2 p1 p2 (OpenCV's 5-term model).
  bool fit_k3 = true;
  /// Outlier threshold and 3D prediction grid of the report.
  double outlier_sigma = 3.0;
  int uncertainty_grid = 5;
};

struct BoardCalibrationStats {
  int pairs_given = 0;
  int pairs_used = 0; ///< board found in both views
  int views_found[2] = {0, 0};
  /// cv::calibrateCamera RMS per camera over its own views (px per corner).
  double mono_rms_px[2] = {0, 0};
  /// cv::stereoCalibrate RMS (px per corner, both views).
  double stereo_rms_px = 0;
  /// Names of the pairs left out (board not found in a view).
  std::vector<std::string> skipped;
};

struct BoardCalibration {
  PinholeStereo params;
  CalibrationReport report;
  /// The corners seen in both views of a used pair: world_mm in the left
  /// camera frame (through the refined board pose), frame = pair index,
  /// id = corner id. The report's residuals follow this order.
  std::vector<Correspondence> corners;
  /// T_left_board per used pair (in the order of `corners`' frames).
  std::vector<Eigen::Isometry3d> left_from_board;
  BoardCalibrationStats stats;
};

/// Corners of `board` in one 8- or 16-bit gray image; found = false when
/// the board is not there (ChArUco: fewer than min_corners corners).
BoardDetection detect_board(const cv::Mat &gray, const BoardSpec &board,
                            int min_corners = 8);

/// One stereo pair: the detections and a name for messages.
struct BoardPair {
  BoardDetection view[2];
  std::string name;
};

/// Calibrates both cameras and the extrinsics. Throws
/// poscom::Error("<source>: <field>: <problem>") with too few usable pairs
/// or when OpenCV fails.
BoardCalibration calibrate_boards(const std::vector<BoardPair> &pairs,
                                  const BoardCalibrationOptions &opts,
                                  const std::string &source = "board images");

/// Lines on the board stages: pairs used and skipped, mono and stereo RMS.
std::string format_board_stats(const BoardCalibrationStats &s);

} // namespace poscom
