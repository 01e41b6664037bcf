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

} // namespace poscom
