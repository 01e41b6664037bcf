// Calibration boards: a plain chessboard or a ChArUco board (OpenCV 4.6
// contrib aruco), described by one string so that the tools, the renderer
// and the calibration agree on the same corners.
//
// Board frame (mm) as OpenCV's CharucoBoard has it: x along the rows, y
// down the columns, z into the board, so a camera sees the printed face
// from -z and a board facing it squarely has T_cam_board's rotation near
// identity. The squares cover [0, squares_x * square] x [0, squares_y *
// square]. Corner k of board_corners_mm() is what the detector returns as
// corner k (chessboard: row-major from the top-left inner corner as the
// camera sees it; ChArUco: the charuco id).
#pragma once

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace poscom {

struct BoardSpec {
  enum class Kind { kChessboard, kCharuco };
  Kind kind = Kind::kChessboard;
  /// Chessboard: inner corners per row and per column. ChArUco: squares.
  int cols = 0;
  int rows = 0;
  double square_mm = 0;
  /// ChArUco only: marker side (mm) and dictionary (cv::aruco::DICT_*).
  double marker_mm = 0;
  int dictionary = -1;
  std::string dictionary_name;

  /// Squares along x and y (chessboard: inner corners + 1).
  int squares_x() const;
  int squares_y() const;
  /// Inner corners of the board: cols * rows or (cols-1) * (rows-1).
  int corner_count() const;
  /// "chessboard 9x6 inner corners, 25 mm squares" and the like.
  std::string describe() const;
};

/// Parses "chessboard:COLSxROWS:SQUARE_MM" (inner corners, COLS != ROWS so
/// the corner order is not ambiguous) or
/// "charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT" (squares, >= 3 each;
/// DICT e.g. DICT_5X5_100, MARKER_MM < SQUARE_MM). Throws poscom::Error
/// ("board: '<text>': <problem>").
BoardSpec parse_board_spec(const std::string &text);

/// Corner k of the board in the board frame (mm, z = 0).
std::vector<cv::Point3f> board_corners_mm(const BoardSpec &b);

/// The OpenCV board of a ChArUco spec (its markers' corners and ids define
/// the printed layout). Throws poscom::Error for a chessboard spec.
cv::Ptr<cv::aruco::CharucoBoard> charuco_board(const BoardSpec &b);

} // namespace poscom
