#include "poscom/train/print_raster.h"

#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

// Fraction of pixel [i, i+1) inside [a, b), per pixel of a 1-D span.
std::vector<double> coverage_1d(double a, double b, int n, int *first) {
  const int i0 = std::max(0, static_cast<int>(std::floor(a)));
  const int i1 = std::min(n, static_cast<int>(std::ceil(b)));
  *first = i0;
  std::vector<double> c;
  for (int i = i0; i < i1; ++i)
    c.push_back(std::max(0.0, std::min(b, i + 1.0) - std::max(a, double(i))));
  return c;
}

void draw_rect(cv::Mat &img, const PrintRect &r, const Eigen::Vector4d &reg,
               double px_per_mm) {
  int x0 = 0, y0 = 0;
  const auto cx =
      coverage_1d((r.x_mm - reg[0]) * px_per_mm,
                  (r.x_mm + r.w_mm - reg[0]) * px_per_mm, img.cols, &x0);
  const auto cy =
      coverage_1d((r.y_mm - reg[1]) * px_per_mm,
                  (r.y_mm + r.h_mm - reg[1]) * px_per_mm, img.rows, &y0);
  for (size_t j = 0; j < cy.size(); ++j) {
    float *row = img.ptr<float>(y0 + static_cast<int>(j));
    for (size_t i = 0; i < cx.size(); ++i) {
      const double a = cx[i] * cy[j];
      float &v = row[x0 + i];
      v = static_cast<float>(v * (1 - a) + r.gray * a);
    }
  }
}

void draw_text(cv::Mat &img, const PrintText &t, const Eigen::Vector4d &reg,
               double px_per_mm) {
  const double cap_px = 0.7 * t.size_mm * px_per_mm;
  int base = 0;
  const cv::Size unit =
      cv::getTextSize("H", cv::FONT_HERSHEY_SIMPLEX, 1.0, 1, &base);
  const double scale = cap_px / std::max(1, unit.height);
  const cv::Point org(static_cast<int>((t.x_mm - reg[0]) * px_per_mm),
                      static_cast<int>((t.y_mm - reg[1]) * px_per_mm));
  cv::putText(img, t.text, org, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0),
              std::max(1, static_cast<int>(std::lround(scale * 1.5))),
              cv::LINE_AA);
}

} // namespace

cv::Mat rasterize_region(const PrintPage &page, const Eigen::Vector4d &region,
                         const RasterOptions &o) {
  if (!(o.dpi > 0 && o.dpi <= 4800))
    throw Error("raster: dpi must be in (0, 4800]");
  const double px_per_mm = o.dpi / 25.4;
  const int w = static_cast<int>(std::ceil(region[2] * px_per_mm - 1e-9));
  const int h = static_cast<int>(std::ceil(region[3] * px_per_mm - 1e-9));
  if (w <= 0 || h <= 0 || static_cast<double>(w) * h > 4e8)
    throw Error("raster: region of " + std::to_string(w) + " x " +
                std::to_string(h) + " px is empty or too large");
  cv::Mat img(h, w, CV_32F, cv::Scalar(255.0f));
  for (const auto &r : page.rects)
    draw_rect(img, r, region, px_per_mm);
  cv::Mat out;
  img.convertTo(out, CV_8U); // rounds to nearest
  if (o.draw_text)
    for (const auto &t : page.texts)
      draw_text(out, t, region, px_per_mm);
  return out;
}

cv::Mat rasterize_page(const PrintPage &page, const RasterOptions &o) {
  return rasterize_region(page, {0, 0, page.width_mm, page.height_mm}, o);
}

std::vector<std::string> write_png(const PrintDocument &doc,
                                   const std::string &path,
                                   const RasterOptions &o) {
  std::vector<std::string> files;
  std::string stem = path;
  if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".png")
    stem = stem.substr(0, stem.size() - 4);
  for (size_t i = 0; i < doc.pages.size(); ++i) {
    const std::string f = doc.pages.size() == 1
                              ? path
                              : stem + "-p" + std::to_string(i + 1) + ".png";
    const cv::Mat img = rasterize_page(doc.pages[i], o);
    bool ok = false;
    try {
      ok = cv::imwrite(f, img);
    } catch (const cv::Exception &) {
      ok = false;
    }
    if (!ok)
      throw Error(f + ": cannot write PNG");
    files.push_back(f);
  }
  return files;
}

cv::Mat rasterize_card_texture(const PrintPage &page, const PlacedTarget &t,
                               double dpi, double *mm_per_px) {
  const TargetGeometry &g = t.entry.geometry;
  const double mpp = 25.4 / dpi;
  // Whole pixels, centred on the origin, as the renderer maps textures.
  const int cols = static_cast<int>(
      std::ceil((g.total_width_mm() + 2 * g.margin_mm) / mpp - 1e-9));
  const int rows = static_cast<int>(
      std::ceil((g.stripe_length_mm + 2 * g.margin_mm) / mpp - 1e-9));
  const Eigen::Vector4d region(t.origin_mm.x() - cols * mpp / 2,
                               t.origin_mm.y() - rows * mpp / 2, cols * mpp,
                               rows * mpp);
  RasterOptions o;
  o.dpi = dpi;
  o.draw_text = false;
  if (mm_per_px)
    *mm_per_px = mpp;
  return rasterize_region(page, region, o);
}

cv::Mat gray_to_reflectance(const cv::Mat &gray, const PrinterResponse &r,
                            double paper_reflectance) {
  if (gray.empty() || gray.type() != CV_8UC1)
    throw Error("texture: must be a non-empty 8-bit gray image");
  float lut[256];
  for (int v = 0; v < 256; ++v)
    lut[v] = static_cast<float>(paper_reflectance * r.ratio_for_gray(v));
  cv::Mat out(gray.size(), CV_32F);
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x)
      out.at<float>(y, x) = lut[gray.at<uchar>(y, x)];
  return out;
}

} // namespace poscom
