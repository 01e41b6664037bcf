#include "poscom/render/image_polygon_paint.h"

#include "poscom/core/error.h"
#include "poscom/render/polygon_clip.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

inline void apply(float &v, double c, double factor, PaintMode mode) {
  if (mode == PaintMode::kReplace)
    v = float(v * (1 - c) + factor * c);
  else
    v = float(v * (1 - c * (1 - factor)));
}

} // namespace

void paint_polygon(cv::Mat &image, const std::vector<Eigen::Vector2d> &polygon,
                   double factor, PaintMode mode) {
  if (polygon.size() < 3)
    return;
  for (const auto &v : polygon)
    if (!v.allFinite())
      throw Error("polygon: vertices_px: must be finite");
  if (!std::isfinite(factor))
    throw Error("polygon: factor: must be finite");
  // Cut away what lies off the image first: keeps the fill's fixed-point
  // coordinates small whatever the caller passes.
  std::vector<Eigen::Vector2d> poly, scratch;
  clip_polygon(polygon.data(), int(polygon.size()),
               {-3.0, -3.0, image.cols + 2.0, image.rows + 2.0}, poly, scratch);
  if (poly.size() < 3)
    return;
  const int n = int(poly.size());
  const AxisRect pb = bounding_box(poly.data(), n);
  const int x0 = std::max(0, int(std::floor(pb.x0 + 0.5)) - 1);
  const int y0 = std::max(0, int(std::floor(pb.y0 + 0.5)) - 1);
  const int x1 = std::min(image.cols - 1, int(std::ceil(pb.x1 - 0.5)) + 1);
  const int y1 = std::min(image.rows - 1, int(std::ceil(pb.y1 - 0.5)) + 1);
  if (x1 < x0 || y1 < y0)
    return;
  const cv::Rect box(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  // Interior by pixel centre (a fill), boundary pixels by exact clipping:
  // a pixel farther than ~1.5 px from every edge is wholly in or out.
  const int shift = 8;
  std::vector<cv::Point> pts;
  for (const auto &p : poly)
    pts.emplace_back(int(std::lround((p.x() - x0) * (1 << shift))),
                     int(std::lround((p.y() - y0) * (1 << shift))));
  cv::Mat inside = cv::Mat::zeros(box.size(), CV_8U);
  cv::Mat edge = cv::Mat::zeros(box.size(), CV_8U);
  cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{pts}, 255,
               cv::LINE_8, shift);
  cv::polylines(edge, std::vector<std::vector<cv::Point>>{pts}, true, 255, 4,
                cv::LINE_8, shift);
  // Interior in bulk (vectorised), then exact coverage on the outline.
  cv::Mat roi = image(box);
  cv::Mat interior = inside & ~edge;
  if (mode == PaintMode::kReplace)
    roi.setTo(factor, interior);
  else
    cv::Mat(roi * factor).copyTo(roi, interior);
  std::vector<cv::Point> outline;
  cv::findNonZero(edge, outline);
  std::vector<Eigen::Vector2d> sa, sb;
  for (const cv::Point &p : outline) {
    const double x = x0 + p.x, y = y0 + p.y;
    const double c = clipped_area(poly.data(), n,
                                  {x - 0.5, y - 0.5, x + 0.5, y + 0.5}, sa, sb);
    if (c > 0)
      apply(roi.at<float>(p.y, p.x), std::min(1.0, c), factor, mode);
  }
}

std::vector<Eigen::Vector2d> rotated_rectangle(const Eigen::Vector2d &centre,
                                               double length, double width,
                                               double angle_rad) {
  const Eigen::Vector2d a(std::cos(angle_rad), std::sin(angle_rad));
  const Eigen::Vector2d b(-a.y(), a.x());
  const Eigen::Vector2d u = a * (length / 2), v = b * (width / 2);
  return {centre - u - v, centre + u - v, centre + u + v, centre - u + v};
}

} // namespace poscom
