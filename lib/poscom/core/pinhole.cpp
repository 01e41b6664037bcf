#include "poscom/core/pinhole.h"

#include <Eigen/Dense>
#include <cmath>

namespace poscom {

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d &xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (D[0] + r2 * (D[1] + r2 * D[4]));
  const double dx = 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
  const double dy = D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
  return {x * radial + dx, y * radial + dy};
}

std::optional<Eigen::Vector2d>
PinholeCamera::undistort(const Eigen::Vector2d &xd) const {
  if (!has_distortion())
    return xd;
  // Newton on distort(x) = xd with a numeric Jacobian; the fixed-point
  // scheme of cv::undistortPoints stops at ~1e-4 px, too coarse for a
  // renderer that must be right to 0.005 px.
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d r = distort(x) - xd;
    if (r.squaredNorm() < 1e-26)
      return x;
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(x + Eigen::Vector2d(h, 0)) -
                distort(x - Eigen::Vector2d(h, 0))) /
               (2 * h);
    J.col(1) = (distort(x + Eigen::Vector2d(0, h)) -
                distort(x - Eigen::Vector2d(0, h))) /
               (2 * h);
    if (std::abs(J.determinant()) < 1e-9)
      return std::nullopt;
    x -= J.inverse() * r;
    if (!x.allFinite())
      return std::nullopt;
  }
  if ((distort(x) - xd).norm() < 1e-10)
    return x;
  return std::nullopt;
}

std::optional<Eigen::Vector2d>
PinholeCamera::project(const Eigen::Vector3d &X_cam) const {
  if (!(X_cam.z() > 1e-9))
    return std::nullopt;
  const Eigen::Vector2d xd = distort(X_cam.head<2>() / X_cam.z());
  return Eigen::Vector2d(K(0, 0) * xd.x() + K(0, 1) * xd.y() + K(0, 2),
                         K(1, 1) * xd.y() + K(1, 2));
}

std::optional<Eigen::Vector2d>
PinholeCamera::pixel_to_normalized(const Eigen::Vector2d &px) const {
  const double y = (px.y() - K(1, 2)) / K(1, 1);
  const double x = (px.x() - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return undistort({x, y});
}

Eigen::Vector2d
PinholeCamera::normalized_to_ideal_pixel(const Eigen::Vector2d &xn) const {
  return {K(0, 0) * xn.x() + K(0, 1) * xn.y() + K(0, 2),
          K(1, 1) * xn.y() + K(1, 2)};
}

} // namespace poscom
