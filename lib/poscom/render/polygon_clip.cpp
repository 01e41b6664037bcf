#include "poscom/render/polygon_clip.h"

#include <algorithm>
#include <cmath>

namespace poscom {

double polygon_area(const Eigen::Vector2d *pts, int n) {
  double s = 0;
  for (int i = 0, j = n - 1; i < n; j = i++)
    s += pts[j].x() * pts[i].y() - pts[i].x() * pts[j].y();
  return 0.5 * s;
}

namespace {

// One Sutherland-Hodgman pass against the half plane sign * (p[axis] -
// limit) >= 0.
void clip_half_plane(const std::vector<Eigen::Vector2d> &in,
                     std::vector<Eigen::Vector2d> &out, int axis, double limit,
                     double sign) {
  out.clear();
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d &p = in[(i + n - 1) % n], &q = in[i];
    const double dp = sign * (p[axis] - limit), dq = sign * (q[axis] - limit);
    if (dq >= 0) {
      if (dp < 0)
        out.push_back(p + (q - p) * (dp / (dp - dq)));
      out.push_back(q);
    } else if (dp >= 0) {
      out.push_back(p + (q - p) * (dp / (dp - dq)));
    }
  }
}

} // namespace

void clip_polygon(const Eigen::Vector2d *pts, int n, const AxisRect &rect,
                  std::vector<Eigen::Vector2d> &a,
                  std::vector<Eigen::Vector2d> &b) {
  a.assign(pts, pts + n);
  clip_half_plane(a, b, 0, rect.x0, 1);
  clip_half_plane(b, a, 0, rect.x1, -1);
  clip_half_plane(a, b, 1, rect.y0, 1);
  clip_half_plane(b, a, 1, rect.y1, -1);
}

double clipped_area(const Eigen::Vector2d *pts, int n, const AxisRect &rect,
                    std::vector<Eigen::Vector2d> &a,
                    std::vector<Eigen::Vector2d> &b) {
  clip_polygon(pts, n, rect, a, b);
  if (a.size() < 3)
    return 0;
  return std::abs(polygon_area(a.data(), static_cast<int>(a.size())));
}

double covered_fraction(const Eigen::Vector2d *pts, int n, double area_abs,
                        const AxisRect &bbox, const AxisRect &rect,
                        std::vector<Eigen::Vector2d> &a,
                        std::vector<Eigen::Vector2d> &b, bool *clipped) {
  if (bbox.x0 >= rect.x0 && bbox.x1 <= rect.x1 && bbox.y0 >= rect.y0 &&
      bbox.y1 <= rect.y1)
    return 1;
  if (bbox.x1 <= rect.x0 || bbox.x0 >= rect.x1 || bbox.y1 <= rect.y0 ||
      bbox.y0 >= rect.y1)
    return 0;
  if (clipped)
    *clipped = true;
  return std::min(1.0, clipped_area(pts, n, rect, a, b) / area_abs);
}

AxisRect bounding_box(const Eigen::Vector2d *pts, int n) {
  AxisRect r{pts[0].x(), pts[0].y(), pts[0].x(), pts[0].y()};
  for (int i = 1; i < n; ++i) {
    r.x0 = std::min(r.x0, pts[i].x());
    r.x1 = std::max(r.x1, pts[i].x());
    r.y0 = std::min(r.y0, pts[i].y());
    r.y1 = std::max(r.y1, pts[i].y());
  }
  return r;
}

} // namespace poscom
