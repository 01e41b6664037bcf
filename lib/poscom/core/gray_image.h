// The one image form the library's pixel code takes: single-channel 8-bit
// or 16-bit. Reading image files is the tools' business (tools/common).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace poscom {

/// Throws poscom::Error(`what`: problem) unless `image` is a non-empty
/// single-channel CV_8U or CV_16U image.
void check_gray_image(const cv::Mat &image, const std::string &what);

} // namespace poscom
