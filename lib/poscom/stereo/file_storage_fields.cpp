#include "poscom/stereo/file_storage_fields.h"

#include "poscom/core/error.h"

#include <cctype>
#include <cmath>
#include <cstdlib>

namespace poscom::detail {

bool has_key(const cv::FileStorage &fs, const std::string &key) {
  return !fs[key].empty() && !fs[key].isNone();
}

namespace {

// An !!opencv-matrix whose rows x cols disagree with its data: OpenCV
// allocates rows x cols before reading the data, so a 100-byte file saying
// "cols: 2147483647" asks for 16 GB (found by fuzz_calibration). Refused
// here, before OpenCV sees it.
void check_matrix_header(const cv::FileNode &node, const std::string &key,
                         const std::string &source) {
  if (!node.isMap())
    return; // not a matrix: OpenCV's own error follows
  const cv::FileNode rows = node["rows"], cols = node["cols"], dt = node["dt"],
                     data = node["data"];
  if (!rows.isInt() || !cols.isInt() || !dt.isString() || !data.isSeq())
    throw Error(source + ": " + key +
                ": not a numeric matrix (needs rows, cols, dt, data)");
  const std::string type = static_cast<std::string>(dt);
  const long long channels =
      std::isdigit(static_cast<unsigned char>(type.empty() ? 'x' : type[0]))
          ? std::atoll(type.c_str())
          : 1;
  const long long r = static_cast<int>(rows), c = static_cast<int>(cols);
  // In double: r * c * channels can overflow 64-bit integers.
  if (r < 0 || c < 0 || channels < 1 || channels > 4 ||
      double(r) * double(c) * double(channels) != double(data.size()))
    throw Error(source + ": " + key + ": rows x cols (" + std::to_string(r) +
                " x " + std::to_string(c) + ") does not match its " +
                std::to_string(data.size()) + " values");
}

} // namespace

cv::Mat read_mat(const cv::FileStorage &fs, const std::string &key,
                 const std::string &source) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone())
    throw Error(source + ": " + key + ": missing");
  cv::Mat m;
  try {
    if (node.isSeq()) {
      std::vector<double> v;
      node >> v;
      m = cv::Mat(v, true).reshape(1, 1);
    } else if (node.isReal() || node.isInt()) {
      m = cv::Mat(1, 1, CV_64F, cv::Scalar(static_cast<double>(node)));
    } else {
      check_matrix_header(node, key, source);
      node >> m;
    }
  } catch (const cv::Exception &) {
    throw Error(source + ": " + key + ": not a numeric matrix");
  }
  if (m.empty())
    throw Error(source + ": " + key + ": not a numeric matrix");
  m.convertTo(m, CV_64F);
  for (int i = 0; i < static_cast<int>(m.total()); ++i)
    if (!std::isfinite(m.at<double>(i)))
      throw Error(source + ": " + key + ": not finite");
  return m;
}

std::vector<double> read_values(const cv::FileStorage &fs,
                                const std::string &key, size_t n,
                                const std::string &source) {
  const cv::Mat m = read_mat(fs, key, source);
  if (m.total() != n)
    throw Error(source + ": " + key + ": expected " + std::to_string(n) +
                " values, got " + std::to_string(m.total()));
  return std::vector<double>(m.begin<double>(), m.end<double>());
}

int read_int(const cv::FileStorage &fs, const std::string &key,
             const std::string &source) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone())
    throw Error(source + ": " + key + ": missing");
  if (!node.isInt() && !node.isReal())
    throw Error(source + ": " + key + ": not a number");
  const double v = static_cast<double>(node);
  if (!std::isfinite(v) || v != std::round(v))
    throw Error(source + ": " + key + ": not an integer");
  // Casting a double beyond int's range is undefined behaviour.
  if (std::abs(v) > 2147483647.0)
    throw Error(source + ": " + key + ": out of range");
  return static_cast<int>(v);
}

cv::Mat to_cv(const Eigen::MatrixXd &m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c)
      out.at<double>(r, c) = m(r, c);
  return out;
}

} // namespace poscom::detail
