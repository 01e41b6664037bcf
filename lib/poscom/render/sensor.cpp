#include "poscom/render/sensor.h"

#include "poscom/core/error.h"
#include "poscom/render/image_polygon_paint.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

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
  cv::Mat irr(h, w, CV_32F);
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
  const double half_diag = std::hypot(w, h) / 2;
  const double gx = c.lighting_gradient.x() / half_diag;
  const double gy = c.lighting_gradient.y() / half_diag;
  for (int y = 0; y < h; ++y) {
    float *row = irr.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      row[x] = float(
          std::max(0.0, c.lighting_gain * (1 + gx * (x - cx) + gy * (y - cy))));
  }
  for (const auto &s : c.shadows)
    if (s.view == view)
      paint_polygon(irr, s.vertices_px, s.factor, PaintMode::kMultiply);
  cv::Mat linear = reflectance.mul(irr);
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
  const bool noisy = c.electrons_per_dn > 0 || c.read_noise_dn > 0;
  std::mt19937_64 rng(c.seed * 0xD1B54A32D192ED03ull + 104729 * (view + 1));
  std::normal_distribution<double> normal(0, 1);
  cv::Mat out(linear.size(), c.bit_depth == 8 ? CV_8U : CV_16U);
  for (int y = 0; y < linear.rows; ++y) {
    const float *in = linear.ptr<float>(y);
    for (int x = 0; x < linear.cols; ++x) {
      const double l = std::clamp(double(in[x]), 0.0, 1.0);
      double v =
          c.black_level + span * (c.gamma == 1 ? l : std::pow(l, c.gamma));
      if (noisy) {
        double var = c.read_noise_dn * c.read_noise_dn;
        if (c.electrons_per_dn > 0)
          var += (v - c.black_level) / c.electrons_per_dn;
        v += std::sqrt(var) * normal(rng);
      }
      v = std::clamp(std::round(v), 0.0, white);
      if (c.bit_depth == 8)
        out.ptr<uint8_t>(y)[x] = uint8_t(v);
      else
        out.ptr<uint16_t>(y)[x] = uint16_t(v);
    }
  }
  return out;
}

} // namespace poscom
