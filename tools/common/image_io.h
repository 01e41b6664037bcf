// Reading images for the tools with errors a user can act on.
#pragma once

#include "poscom/core/gray_image.h"

#include <opencv2/core.hpp>
#include <string>

namespace poscom {

/// Load an image as single-channel 8-bit or 16-bit (colour is converted to
/// gray). Throws poscom::Error naming the file when it is missing, not an
/// image, empty, or of a depth the detector does not take.
cv::Mat load_gray_image(const std::string &path);

} // namespace poscom
