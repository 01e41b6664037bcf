// A printed gray-step chart (poscom-target --gray-steps) as a camera with a
// given response sees it, and the rectangle of its steps in the image.
#pragma once

#include "poscom/train/print_layout.h"
#include "poscom/train/print_raster.h"
#include "poscom/train/printer_response.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

namespace poscom::test {

struct SeenChart {
  cv::Mat image;  // CV_8UC1
  cv::Rect steps; // the patches, px
  std::vector<double> grays;
};

/// v = black + span * reflectance^gamma + noise (DN), at 100 dpi.
inline SeenChart seen_gray_chart(double gamma, double black_dn, double span_dn,
                                 double noise_dn, uint64_t seed) {
  SeenChart c;
  c.grays = {0, 32, 64, 96, 128, 160, 192, 224, 255};
  PrintOptions po;
  po.sheet = SheetSize::kFit;
  const PrintDocument doc = layout_gray_steps(c.grays, po);
  RasterOptions ro;
  ro.dpi = 100;
  ro.draw_text = false;
  const cv::Mat chart = rasterize_page(doc.pages[0], ro);
  const PrinterResponse printer = PrinterResponse::thesis_default();
  c.image = cv::Mat(chart.size(), CV_8UC1);
  cv::RNG rng(seed);
  for (int y = 0; y < chart.rows; ++y)
    for (int x = 0; x < chart.cols; ++x) {
      const double rho = printer.ratio_for_gray(chart.at<uchar>(y, x));
      c.image.at<uchar>(y, x) = cv::saturate_cast<uchar>(
          black_dn + span_dn * std::pow(rho, gamma) + rng.gaussian(noise_dn));
    }
  // The steps' rect from the layout (mm -> px).
  const double ppm = ro.dpi / 25.4;
  const PrintRect &a = doc.pages[0].rects[1], &b = doc.pages[0].rects[9];
  c.steps = cv::Rect(int(std::ceil(a.x_mm * ppm)), int(std::ceil(a.y_mm * ppm)),
                     int((b.x_mm + b.w_mm - a.x_mm) * ppm), int(a.h_mm * ppm));
  return c;
}

} // namespace poscom::test
