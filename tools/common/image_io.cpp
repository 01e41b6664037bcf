#include "image_io.h"

#include "poscom/core/error.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace poscom {

cv::Mat load_gray_image(const std::string &path) {
  if (!std::ifstream(path))
    throw Error(path + ": cannot open image file");
  cv::Mat img = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (img.empty())
    throw Error(path + ": not a readable image");
  if (img.channels() == 3)
    cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
  else if (img.channels() == 4)
    cv::cvtColor(img, img, cv::COLOR_BGRA2GRAY);
  if (img.depth() != CV_8U && img.depth() != CV_16U)
    throw Error(path + ": unsupported pixel depth (use 8-bit or 16-bit)");
  check_gray_image(img, path);
  return img;
}

} // namespace poscom
