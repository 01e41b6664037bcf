#include "poscom/core/board.h"

#include "poscom/core/error.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace poscom {

namespace {

struct DictName {
  const char *name;
  int id;
};

const DictName kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
};

std::vector<std::string> split(const std::string &s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s)
    if (c == sep)
      out.emplace_back();
    else
      out.back().push_back(c);
  return out;
}

int parse_count(const std::string &s, const std::string &what,
                const std::string &err) {
  char *end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < 2 || v > 100)
    throw Error(err + what + " '" + s + "' is not an integer in 2..100");
  return int(v);
}

double parse_mm(const std::string &s, const std::string &what,
                const std::string &err) {
  char *end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v) || v <= 0 || v > 1e4)
    throw Error(err + what + " '" + s + "' is not a size in mm in (0, 10000]");
  return v;
}

} // namespace

int BoardSpec::squares_x() const {
  return kind == Kind::kChessboard ? cols + 1 : cols;
}
int BoardSpec::squares_y() const {
  return kind == Kind::kChessboard ? rows + 1 : rows;
}
int BoardSpec::corner_count() const {
  return (squares_x() - 1) * (squares_y() - 1);
}

std::string BoardSpec::describe() const {
  std::ostringstream o;
  if (kind == Kind::kChessboard)
    o << "chessboard " << cols << "x" << rows << " inner corners, " << square_mm
      << " mm squares";
  else
    o << "ChArUco " << cols << "x" << rows << " squares, " << square_mm
      << " mm squares, " << marker_mm << " mm markers " << dictionary_name;
  return o.str();
}

BoardSpec parse_board_spec(const std::string &text) {
  const std::string err = "board: '" + text + "': ";
  const auto f = split(text, ':');
  BoardSpec b;
  if (f[0] == "chessboard") {
    if (f.size() != 3)
      throw Error(err + "expected chessboard:COLSxROWS:SQUARE_MM");
  } else if (f[0] == "charuco") {
    if (f.size() != 5)
      throw Error(err + "expected charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT");
    b.kind = BoardSpec::Kind::kCharuco;
  } else {
    throw Error(err + "kind '" + f[0] + "' is not chessboard or charuco");
  }
  const auto size = split(f[1], 'x');
  if (size.size() != 2)
    throw Error(err + "size '" + f[1] + "' is not COLSxROWS");
  b.cols = parse_count(size[0], "COLS", err);
  b.rows = parse_count(size[1], "ROWS", err);
  b.square_mm = parse_mm(f[2], "SQUARE_MM", err);
  if (b.kind == BoardSpec::Kind::kChessboard) {
    // A square grid of inner corners can be read turned by 90 deg, which
    // would mix up corners between the two views of a pair.
    if (b.cols == b.rows)
      throw Error(err + "COLS and ROWS must differ (a square grid has no "
                        "unambiguous corner order)");
    return b;
  }
  if (b.cols < 3 || b.rows < 3)
    throw Error(err + "a ChArUco board needs at least 3x3 squares");
  b.marker_mm = parse_mm(f[3], "MARKER_MM", err);
  if (b.marker_mm >= b.square_mm)
    throw Error(err + "MARKER_MM must be smaller than SQUARE_MM");
  b.dictionary_name = f[4];
  for (const auto &d : kDictionaries)
    if (f[4] == d.name)
      b.dictionary = d.id;
  if (b.dictionary < 0)
    throw Error(err + "dictionary '" + f[4] +
                "' is not an OpenCV DICT_* name (e.g. DICT_5X5_100)");
  const int markers = b.cols * b.rows / 2;
  const int have =
      cv::aruco::getPredefinedDictionary(b.dictionary)->bytesList.rows;
  if (markers > have)
    throw Error(err + "the board needs " + std::to_string(markers) +
                " markers, " + f[4] + " has " + std::to_string(have));
  return b;
}

std::vector<cv::Point3f> board_corners_mm(const BoardSpec &b) {
  if (b.kind == BoardSpec::Kind::kCharuco)
    return charuco_board(b)->chessboardCorners;
  std::vector<cv::Point3f> out;
  const float s = float(b.square_mm);
  for (int j = 0; j < b.rows; ++j)
    for (int i = 0; i < b.cols; ++i)
      out.emplace_back(float(i + 1) * s, float(j + 1) * s, 0.f);
  return out;
}

cv::Ptr<cv::aruco::CharucoBoard> charuco_board(const BoardSpec &b) {
  if (b.kind != BoardSpec::Kind::kCharuco)
    throw Error("board: " + b.describe() + ": not a ChArUco board");
  return cv::aruco::CharucoBoard::create(
      b.cols, b.rows, float(b.square_mm), float(b.marker_mm),
      cv::aruco::getPredefinedDictionary(b.dictionary));
}

} // namespace poscom
