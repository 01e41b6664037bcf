#include "poscom/detect/tracker_regions.h"

#include "poscom/detect/homography.h"
#include "poscom/detect/target_mark.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

namespace poscom {

Eigen::Vector2d mean_of(const Vertices &v) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto &p : v)
    c += p;
  return c / static_cast<double>(v.size());
}

Vertices aligned_to(const Vertices &d, const Vertices &ref) {
  double ss[2] = {0, 0};
  for (int i = 0; i < 8; ++i) {
    ss[0] += (d[i] - ref[i]).squaredNorm();
    ss[1] += (d[TargetGeometry::kHalfTurn[i]] - ref[i]).squaredNorm();
  }
  if (ss[0] <= ss[1])
    return d;
  Vertices out;
  for (int i = 0; i < 8; ++i)
    out[i] = d[TargetGeometry::kHalfTurn[i]];
  return out;
}

double clearance(const Vertices &v, const cv::Rect &r, const cv::Size &frame) {
  double c = 1e9;
  for (const auto &p : v) {
    if (r.x > 0)
      c = std::min(c, p.x() - r.x);
    if (r.y > 0)
      c = std::min(c, p.y() - r.y);
    if (r.x + r.width < frame.width)
      c = std::min(c, r.x + r.width - 1 - p.x());
    if (r.y + r.height < frame.height)
      c = std::min(c, r.y + r.height - 1 - p.y());
  }
  return c;
}

bool inside_hull(const Vertices &v, const Eigen::Vector2d &p) {
  std::vector<cv::Point2f> pts, hull;
  for (const auto &q : v)
    pts.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  cv::convexHull(pts, hull);
  return cv::pointPolygonTest(
             hull,
             cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())),
             false) >= 0;
}

bool all_inside(const Vertices &v, const cv::Size &frame) {
  for (const auto &p : v)
    if (!(p.x() >= -0.5 && p.y() >= -0.5 && p.x() <= frame.width - 0.5 &&
          p.y() <= frame.height - 0.5))
      return false;
  return true;
}

RegionExtent region_extent(const DetectorOptions &o, const Vertices &v,
                           const TargetGeometry &g) {
  const auto model = g.vertices_2d_mm();
  const double w = g.stripe_width_mm;
  const double off = std::max(0.2 * w, std::min(g.margin_mm, w) / 2);
  // A marked target's mark is read too (target_mark.h).
  const Eigen::Vector2d mark = mark_reach_mm(g.mark);
  const double hx = std::max(g.total_width_mm() / 2 + off, mark.x()),
               hy = std::max(g.stripe_length_mm / 2 + off, mark.y());
  std::vector<Eigen::Vector2d> corners;
  if (const auto H =
          fit_homography({model.begin(), model.end()}, {v.begin(), v.end()}))
    for (const Eigen::Vector2d &c :
         {Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(hx, -hy),
          Eigen::Vector2d(hx, hy), Eigen::Vector2d(-hx, hy)})
      corners.push_back(apply_homography(*H, c));
  const Eigen::Vector2d centre = mean_of(v);
  double size = 0;
  for (const auto &p : v)
    size = std::max(size, (p - centre).norm());
  bool ok = corners.size() == 4;
  for (const auto &c : corners)
    ok = ok && c.allFinite() && (c - centre).norm() < 3 * size;
  if (!ok) { // degenerate: the vertices' box, doubled
    corners.clear();
    for (const auto &p : v)
      corners.push_back(centre + 2 * (p - centre));
  }
  RegionExtent e;
  for (const auto &c : corners) {
    e.x0 = std::min(e.x0, c.x());
    e.y0 = std::min(e.y0, c.y());
    e.x1 = std::max(e.x1, c.x());
    e.y1 = std::max(e.y1, c.y());
    e.r = std::max(e.r, (c - centre).norm());
  }
  const double reach = o.probe_offset_px;
  e.x0 -= reach;
  e.y0 -= reach;
  e.x1 += reach;
  e.y1 += reach;
  return e;
}

cv::Rect grid_aligned(const DetectorOptions &o, double x0, double y0, double x1,
                      double y1, const cv::Size &frame) {
  const int a = std::lcm(std::max(1, o.scan_spacing_px), 4);
  const int ix0 = std::max(0, static_cast<int>(std::floor(x0 / a)) * a);
  const int iy0 = std::max(0, static_cast<int>(std::floor(y0 / a)) * a);
  const int ix1 = std::min(frame.width, static_cast<int>(std::ceil(x1)) + 1);
  const int iy1 = std::min(frame.height, static_cast<int>(std::ceil(y1)) + 1);
  if (ix1 - ix0 < 16 || iy1 - iy0 < 16)
    return {};
  return {ix0, iy0, ix1 - ix0, iy1 - iy0};
}

cv::Rect card_box(const DetectorOptions &o, const Vertices &v,
                  const TargetGeometry &g, const cv::Size &frame) {
  const auto model = g.vertices_2d_mm();
  double span_px = 0, span_mm = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) {
      span_px = std::max(span_px, (v[i] - v[j]).norm());
      span_mm = std::max(span_mm, (model[i] - model[j]).norm());
    }
  const double grow = 1.5 * g.margin_mm * span_px / span_mm;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto &p : v) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  return grid_aligned(o, x0 - grow, y0 - grow, x1 + grow, y1 + grow, frame);
}

} // namespace poscom
