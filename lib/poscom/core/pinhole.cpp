#include "poscom/core/pinhole.h"

#include <Eigen/Dense>
#include <cmath>

namespace poscom {

namespace {

// OpenCV's tilted-sensor projection (cv::detail::computeTiltProjectionMatrix):
// the sensor turned by tau_x about x, then tau_y about y.
Eigen::Matrix3d tilt_matrix(double tau_x, double tau_y) {
  const double cx = std::cos(tau_x), sx = std::sin(tau_x);
  const double cy = std::cos(tau_y), sy = std::sin(tau_y);
  Eigen::Matrix3d rot_x, rot_y, proj_z;
  rot_x << 1, 0, 0, 0, cx, sx, 0, -sx, cx;
  rot_y << cy, 0, -sy, 0, 1, 0, sy, 0, cy;
  const Eigen::Matrix3d rot_xy = rot_y * rot_x;
  proj_z << rot_xy(2, 2), 0, -rot_xy(0, 2), 0, rot_xy(2, 2), -rot_xy(1, 2), 0,
      0, 1;
  return proj_z * rot_xy;
}

} // namespace

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d &xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (D[0] + r2 * (D[1] + r2 * D[4]));
  const double dx = 2 * D[2] * x * y + D[3] * (r2 + 2 * x * x);
  const double dy = D[2] * (r2 + 2 * y * y) + 2 * D[3] * x * y;
  if (D_more.isZero(0.0)) // the 5-term model, as it always was
    return {x * radial + dx, y * radial + dy};
  // OpenCV's full model (cv::projectPoints): rational radial term, thin
  // prism, then the tilted sensor.
  const Eigen::Matrix<double, 9, 1> &m = D_more;
  const double rational = 1 / (1 + r2 * (m[0] + r2 * (m[1] + r2 * m[2])));
  const double r4 = r2 * r2;
  const Eigen::Vector3d v(x * radial * rational + dx + m[3] * r2 + m[4] * r4,
                          y * radial * rational + dy + m[5] * r2 + m[6] * r4,
                          1.0);
  if (m[7] == 0 && m[8] == 0)
    return v.head<2>();
  const Eigen::Vector3d t = tilt_matrix(m[7], m[8]) * v;
  return t.z() != 0 ? Eigen::Vector2d(t.head<2>() / t.z())
                    : Eigen::Vector2d(t.head<2>());
}

Eigen::VectorXd PinholeCamera::distortion_coefficients() const {
  int n = 5;
  if (!D_more.tail<2>().isZero(0.0))
    n = 14;
  else if (!D_more.segment<4>(3).isZero(0.0))
    n = 12;
  else if (!D_more.head<3>().isZero(0.0))
    n = 8;
  Eigen::VectorXd d(n);
  d.head<5>() = D;
  d.tail(n - 5) = D_more.head(n - 5);
  return d;
}

bool PinholeCamera::set_distortion_coefficients(const std::vector<double> &d) {
  const size_t n = d.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    return false;
  D.setZero();
  D_more.setZero();
  for (size_t i = 0; i < n; ++i)
    (i < 5 ? D[i] : D_more[i - 5]) = d[i];
  return true;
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
