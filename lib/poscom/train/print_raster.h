// Raster (PNG) of print pages: rectangles drawn with exact area coverage
// (each pixel gets the fraction of its square a rectangle covers), not
// cv::rectangle's rounding to whole pixels.
#pragma once

#include "poscom/train/print_layout.h"

#include <opencv2/core.hpp>
#include <string>

namespace poscom {

struct RasterOptions {
  /// Dots per inch of the raster.
  double dpi = 300.0;
  /// Draw the text lines (Hershey font, approximate size); off for textures.
  bool draw_text = true;
};

/// CV_8UC1 raster of the region (x, y, w, h) mm of a page; pixel (i, j)
/// covers [i, i+1) x [j, j+1) in units of 25.4 / dpi mm from the region's
/// top-left corner. Values are printer gray levels (255 = paper).
cv::Mat rasterize_region(const PrintPage &page,
                         const Eigen::Vector4d &region_mm,
                         const RasterOptions &options);

/// Whole page.
cv::Mat rasterize_page(const PrintPage &page, const RasterOptions &options);

/// Write one PNG per page: `path`, or "<stem>-p<N>.png" for several pages.
std::vector<std::string> write_png(const PrintDocument &doc,
                                   const std::string &path,
                                   const RasterOptions &options);

/// The card of one placed target as a renderer texture
/// (RenderTarget::texture): centred on the target origin, covering the
/// surround (not the label band), no text. `mm_per_px` receives the scale.
cv::Mat rasterize_card_texture(const PrintPage &page, const PlacedTarget &t,
                               double dpi, double *mm_per_px);

/// Printer gray levels -> linear reflectance (CV_32F) through the printer
/// response: paper (255) reflects `paper_reflectance`, gray g reflects
/// paper_reflectance * ratio(g).
cv::Mat gray_to_reflectance(const cv::Mat &gray,
                            const PrinterResponse &response,
                            double paper_reflectance);

} // namespace poscom
