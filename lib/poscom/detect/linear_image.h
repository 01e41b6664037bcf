// A non-owning view of a gray image that reads linear intensity through the
// camera-response table, so no linearised copy of the frame is ever made.
#pragma once

#include "poscom/detect/frame_placement.h"
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <opencv2/core.hpp>

namespace poscom {

struct LinearImage {
  const uchar *data = nullptr;
  size_t step = 0;
  /// Bytes from one pixel to the next: 1 (GRAY8), 2 (GRAY16, or the luma of
  /// packed 4:2:2 YUY2 / UYVY given as CV_8UC2: channel 0 is read).
  int pixel_step = 1;
  int width = 0, height = 0;
  bool is16 = false;
  const float *lut = nullptr;
  /// The image in its camera's frame: by default the image is the frame.
  FramePlacement frame;

  LinearImage(const cv::Mat &image, const float *table)
      : data(image.data), step(image.step[0]),
        pixel_step(static_cast<int>(image.elemSize())), width(image.cols),
        height(image.rows), is16(image.depth() == CV_16U),
        lut(table), frame{0, 0, image.cols, image.rows} {}

  float at(int x, int y) const {
    return at_ptr(data + static_cast<size_t>(y) * step +
                  static_cast<size_t>(x) * pixel_step);
  }
  bool inside(int x, int y, int margin = 0) const {
    return x >= margin && y >= margin && x < width - margin &&
           y < height - margin;
  }
  /// Mean of the 2x2 pixels around a sub-pixel position (bilinear); NaN
  /// outside the image.
  float bilinear(double x, double y) const {
    // Range first, in double: a point near a homography's horizon can be
    // billions of pixels out, beyond what an int holds.
    if (!(x >= 0 && y >= 0 && x < width - 1 && y < height - 1))
      return std::numeric_limits<float>::quiet_NaN();
    const int x0 = static_cast<int>(std::floor(x)),
              y0 = static_cast<int>(std::floor(y));
    const float fx = static_cast<float>(x - x0),
                fy = static_cast<float>(y - y0);
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
           fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
  }
  // Axis-generic access: axis 0 walks a row (a = x, b = y), axis 1 a column
  // (a = y, b = x). The fine search is written once for both.
  int size_a(int axis) const { return axis == 0 ? width : height; }
  /// Address of pixel (a, b) and the byte step to (a + 1, b): profiles
  /// along either axis read through one pointer walk.
  const uchar *ptr_ab(int axis, int a, int b) const {
    const int x = axis == 0 ? a : b, y = axis == 0 ? b : a;
    return data + static_cast<size_t>(y) * step +
           static_cast<size_t>(x) * pixel_step;
  }
  std::ptrdiff_t step_a(int axis) const {
    return axis == 0 ? pixel_step : static_cast<std::ptrdiff_t>(step);
  }
  float at_ptr(const uchar *p) const {
    return is16 ? lut[*reinterpret_cast<const uint16_t *>(p)] : lut[*p];
  }
  int size_b(int axis) const { return axis == 0 ? height : width; }
};

} // namespace poscom
