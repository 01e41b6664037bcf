// Opening calibration files with OpenCV's cv::FileStorage safely: the
// checks that keep its parsers from hanging or asserting on malformed input
// (all found by fuzz_calibration), and plain YAML as other tools write it.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <string>

namespace poscom::detail {

/// The whole file as text; a clear error for a missing file or a folder.
std::string read_text_file(const std::string &path);

/// An OpenCV FileStorage file (YAML, JSON or XML as OpenCV writes them)
/// whose top level is a map; throws poscom::Error("<path>: ...").
cv::FileStorage open_file_storage(const std::string &path);

/// A plain YAML file as ROS and Kalibr write it: no "%YAML:1.0" header
/// (OpenCV needs one) and block sequences at their key's indentation
/// (OpenCV refuses them). Both are mended in memory, then the checks of
/// open_file_storage apply. A file with an OpenCV header opens as there.
cv::FileStorage open_plain_yaml(const std::string &path);

/// Runs `read` and turns an OpenCV assertion while reading fields into
/// poscom::Error("<path>: not a readable calibration (...)").
void with_read_errors(const std::string &path,
                      const std::function<void()> &read);

} // namespace poscom::detail
