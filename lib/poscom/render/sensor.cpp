#include "poscom/render/sensor.h"

#include "poscom/core/error.h"
#include "poscom/render/image_polygon_paint.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

void require(bool ok, const char *field, const char *problem) {
  if (!ok)
    throw Error(std::string("conditions: ") + field + ": " + problem);
}

} // namespace

void validate_conditions(const RenderConditions &c) {
  require(std::isfinite(c.lighting_gain) && c.lighting_gain >= 0,
          "lighting_gain", "must be finite and >= 0");
  require(c.lighting_gradient.allFinite(), "lighting_gradient",
          "must be finite");
  require(std::isfinite(c.blur_sigma_px) && c.blur_sigma_px >= 0 &&
              c.blur_sigma_px <= 50,
          "blur_sigma_px", "must be in [0, 50]");
  require(std::isfinite(c.gamma) && c.gamma > 0, "gamma", "must be > 0");
  require(c.bit_depth == 8 || c.bit_depth == 16, "bit_depth",
          "must be 8 or 16");
  const double white = c.bit_depth == 8 ? 255 : 65535;
  require(std::isfinite(c.black_level) && c.black_level >= 0 &&
              c.black_level < white,
          "black_level", "must be in [0, white) DN");
  require(std::isfinite(c.electrons_per_dn) && c.electrons_per_dn >= 0,
          "electrons_per_dn", "must be >= 0");
  require(std::isfinite(c.read_noise_dn) && c.read_noise_dn >= 0,
          "read_noise_dn", "must be >= 0");
  require(c.supersampling >= 1 && c.supersampling <= 64, "supersampling",
          "must be in [1, 64]");
  require(c.clutter_count >= 0, "clutter_count", "must be >= 0");
}

cv::Mat expose(const cv::Mat &reflectance, const RenderConditions &c,
               int view) {
  const int w = reflectance.cols, h = reflectance.rows;
  cv::Mat linear;
  const bool shadows =
      std::any_of(c.shadows.begin(), c.shadows.end(),
                  [view](const ImagePolygon &s) { return s.view == view; });
  if (c.lighting_gradient.isZero(0.0) && !shadows) {
    reflectance.convertTo(linear, CV_32F, c.lighting_gain);
  } else {
    cv::Mat irr(h, w, CV_32F);
    const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
    const double half_diag = std::hypot(w, h) / 2;
    const double gx = c.lighting_gradient.x() / half_diag;
    const double gy = c.lighting_gradient.y() / half_diag;
    for (int y = 0; y < h; ++y) {
      float *row = irr.ptr<float>(y);
      const double base = c.lighting_gain * (1 + gy * (y - cy) - gx * cx);
      const double step = c.lighting_gain * gx;
      for (int x = 0; x < w; ++x)
        row[x] = float(std::max(0.0, base + step * x));
    }
    for (const auto &s : c.shadows)
      if (s.view == view)
        paint_polygon(irr, s.vertices_px, s.factor, PaintMode::kMultiply);
    linear = reflectance.mul(irr);
  }
  if (c.blur_sigma_px > 0) {
    const int k = 2 * int(std::ceil(4 * c.blur_sigma_px)) + 1;
    cv::GaussianBlur(linear, linear, cv::Size(k, k), c.blur_sigma_px,
                     c.blur_sigma_px, cv::BORDER_REFLECT);
  }
  return linear;
}

cv::Mat sensor_output(const cv::Mat &linear, const RenderConditions &c,
                      int view) {
  const double white = c.bit_depth == 8 ? 255 : 65535;
  const double span = white - c.black_level;
  // Whole-image operations (vectorised by OpenCV) on per-thread scratch
  // buffers; linear >= 0 always.
  thread_local cv::Mat signal, normal, sigma;
  cv::min(linear, 1.0, signal);
  if (c.gamma != 1)
    cv::pow(signal, c.gamma, signal);
  signal.convertTo(signal, CV_32F, span);
  if (c.electrons_per_dn > 0 || c.read_noise_dn > 0) {
    // Standard normals from one seeded generator (OpenCV's, the same on
    // every platform), scaled by the per-pixel sigma.
    normal.create(linear.size(), CV_32F);
    cv::RNG rng(c.seed * 0xD1B54A32D192ED03ull + 104729 * uint64_t(view + 1) +
                1);
    rng.fill(normal, cv::RNG::NORMAL, 0.0, 1.0);
    const double inv_e = c.electrons_per_dn > 0 ? 1 / c.electrons_per_dn : 0;
    signal.convertTo(sigma, CV_32F, inv_e, c.read_noise_dn * c.read_noise_dn);
    cv::sqrt(sigma, sigma);
    cv::multiply(sigma, normal, sigma);
    cv::add(signal, sigma, signal);
  }
  cv::Mat result; // convertTo rounds to nearest and saturates
  signal.convertTo(result, c.bit_depth == 8 ? CV_8U : CV_16U, 1.0,
                   c.black_level);
  return result;
}

} // namespace poscom
