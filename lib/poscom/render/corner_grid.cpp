#include "poscom/render/corner_grid.h"

#include <Eigen/Dense>
#include <cmath>

namespace poscom {

std::optional<Eigen::Vector2d> undistort_from(const PinholeCamera &cam,
                                              const Eigen::Vector2d &xd,
                                              const Eigen::Vector2d &start) {
  const auto &D = cam.D;
  const double k1 = D[0], k2 = D[1], p1 = D[2], p2 = D[3], k3 = D[4];
  Eigen::Vector2d p = start;
  for (int it = 0; it < 30; ++it) {
    const double x = p.x(), y = p.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dr = k1 + r2 * (2 * k2 + 3 * k3 * r2); // d radial / d r2
    const Eigen::Vector2d f(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * radial + p1 * (r2 + 2 * y * y) +
                                2 * p2 * x * y);
    const Eigen::Vector2d r = f - xd;
    if (r.squaredNorm() < 1e-26)
      return p;
    const double a = radial + 2 * x * x * dr + 2 * p1 * y + 6 * p2 * x;
    const double b = 2 * x * y * dr + 2 * p1 * x + 2 * p2 * y;
    const double d = radial + 2 * y * y * dr + 6 * p1 * y + 2 * p2 * x;
    const double det = a * d - b * b;
    if (std::abs(det) < 1e-9)
      return std::nullopt;
    p -= Eigen::Vector2d(d * r.x() - b * r.y(), a * r.y() - b * r.x()) / det;
    if (!p.allFinite())
      return std::nullopt;
  }
  return std::nullopt;
}

CornerGrid map_corners(const PinholeCamera &cam, const Eigen::Matrix3d &H_inv,
                       const cv::Rect &box) {
  CornerGrid g;
  g.cols = box.width + 1;
  const size_t n = size_t(g.cols) * (box.height + 1);
  g.uv.resize(n);
  g.z_mm.resize(n);
  g.valid.assign(n, 0);
  const bool distorted = cam.has_distortion();
  const double fx = cam.K(0, 0), fy = cam.K(1, 1), s = cam.K(0, 1);
  const double cx = cam.K(0, 2), cy = cam.K(1, 2);
  Eigen::Vector2d row_start(0, 0);
  bool have_row_start = false;
  for (int j = 0; j <= box.height; ++j) {
    const double yd = (box.y + j - 0.5 - cy) / fy;
    Eigen::Vector2d prev(0, 0);
    bool have_prev = false;
    for (int i = 0; i <= box.width; ++i) {
      const size_t k = size_t(j) * g.cols + i;
      const Eigen::Vector2d xd((box.x + i - 0.5 - cx - s * yd) / fx, yd);
      std::optional<Eigen::Vector2d> xn = xd;
      if (distorted) {
        const Eigen::Vector2d start = have_prev        ? prev
                                      : have_row_start ? row_start
                                                       : xd;
        xn = undistort_from(cam, xd, start);
        if (!xn) // the warm start can fail near a fold; try the usual way
          xn = cam.undistort(xd);
        if (!xn)
          continue;
        if (!have_prev)
          row_start = *xn;
        prev = *xn;
        have_prev = have_row_start = true;
      }
      const Eigen::Vector3d q = H_inv * Eigen::Vector3d(xn->x(), xn->y(), 1);
      if (!(q.z() > 1e-12))
        continue; // ray parallel to or away from the plane
      g.uv[k] = q.head<2>() / q.z();
      g.z_mm[k] = float(1.0 / q.z());
      g.valid[k] = 1;
    }
  }
  return g;
}

} // namespace poscom
