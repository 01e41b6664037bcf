// Typed reads of the fields of an OpenCV FileStorage (YAML / JSON), shared
// by the calibration readers; each throws poscom::Error("<source>: <field>:
// <problem>").
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace poscom::detail {

/// A numeric matrix field; throws when missing, not numeric or not finite.
cv::Mat read_mat(const cv::FileStorage &fs, const std::string &key,
                 const std::string &source);
/// A matrix field with exactly `n` values (any shape), as doubles.
std::vector<double> read_values(const cv::FileStorage &fs,
                                const std::string &key, size_t n,
                                const std::string &source);
int read_int(const cv::FileStorage &fs, const std::string &key,
             const std::string &source);
bool has_key(const cv::FileStorage &fs, const std::string &key);

/// An Eigen matrix as a CV_64F cv::Mat, for writing a FileStorage field.
cv::Mat to_cv(const Eigen::MatrixXd &m);

} // namespace poscom::detail
