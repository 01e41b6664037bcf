#include "poscom/train/gray_step_response.h"

#include "poscom/core/error.h"
#include "poscom/core/gray_image.h"

#include <cmath>
#include <limits>

namespace poscom {

GrayStepFit fit_gray_steps(const std::vector<double> &rho,
                           const std::vector<double> &v) {
  if (rho.size() != v.size() || rho.size() < 3)
    throw Error("gray steps: need at least 3 patches with values");
  for (double r : rho)
    if (!(r > 0 && r <= 1))
      throw Error("gray steps: reflectance must be in (0, 1]");
  const size_t n = rho.size();
  GrayStepFit best;
  best.rms_dn = std::numeric_limits<double>::infinity();
  for (double g = 0.2; g <= 3.0 + 1e-9; g += 0.002) {
    // v = b + a x with x = rho^g: ordinary least squares in (a, b).
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < n; ++i) {
      const double x = std::pow(rho[i], g);
      sx += x, sy += v[i], sxx += x * x, sxy += x * v[i];
    }
    const double det = n * sxx - sx * sx;
    if (!(det > 0))
      continue;
    const double a = (n * sxy - sx * sy) / det, b = (sy - a * sx) / n;
    double ss = 0;
    for (size_t i = 0; i < n; ++i) {
      const double e = b + a * std::pow(rho[i], g) - v[i];
      ss += e * e;
    }
    const double rms = std::sqrt(ss / n);
    if (a > 0 && rms < best.rms_dn) {
      best.rms_dn = rms;
      best.response.gamma = g;
      best.response.black_level_dn = std::max(0.0, b);
      best.response.white_level_dn = a + b;
    }
  }
  if (!std::isfinite(best.rms_dn))
    throw Error("gray steps: values do not rise with reflectance");
  best.steps = static_cast<int>(n);
  return best;
}

std::vector<double> measure_gray_steps(const cv::Mat &image,
                                       const cv::Rect &rect, int steps) {
  check_gray_image(image, "gray-step image");
  const std::string name =
      "steps rect " + std::to_string(rect.x) + "," + std::to_string(rect.y) +
      "," + std::to_string(rect.width) + "," + std::to_string(rect.height);
  if ((rect & cv::Rect(0, 0, image.cols, image.rows)) != rect ||
      rect.area() == 0)
    throw Error(name + ": empty or outside the image");
  if (steps < 3)
    throw Error(name + ": need at least 3 steps");
  const bool along_x = rect.width >= rect.height;
  const double cell = (along_x ? rect.width : rect.height) / double(steps);
  if (cell < 4)
    throw Error(name + ": cells under 4 px");
  std::vector<double> out;
  for (int k = 0; k < steps; ++k) {
    const int a = static_cast<int>((k + 0.25) * cell);
    const int len = std::max(1, static_cast<int>(0.5 * cell));
    const int across = along_x ? rect.height : rect.width;
    const int b = across / 4, blen = std::max(1, across / 2);
    const cv::Rect r = along_x ? cv::Rect(rect.x + a, rect.y + b, len, blen)
                               : cv::Rect(rect.x + b, rect.y + a, blen, len);
    out.push_back(cv::mean(image(r))[0]);
  }
  return out;
}

} // namespace poscom
