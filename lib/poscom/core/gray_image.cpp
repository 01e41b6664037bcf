#include "poscom/core/gray_image.h"

#include "poscom/core/error.h"

namespace poscom {

void check_gray_image(const cv::Mat &image, const std::string &what) {
  if (image.empty())
    throw Error(what + ": image is empty");
  if (image.channels() != 1)
    throw Error(what + ": expected one channel, got " +
                std::to_string(image.channels()));
  if (image.depth() != CV_8U && image.depth() != CV_16U)
    throw Error(what + ": unsupported pixel depth (use 8-bit or 16-bit)");
}

} // namespace poscom
