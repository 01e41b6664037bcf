#include "poscom/detect/homography.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace poscom {
namespace {

// Similarity that moves the points' centroid to 0 and their mean distance
// to sqrt(2): keeps the DLT well conditioned.
Eigen::Matrix3d normaliser(const std::vector<Eigen::Vector2d> &pts) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto &p : pts)
    c += p;
  c /= static_cast<double>(pts.size());
  double d = 0;
  for (const auto &p : pts)
    d += (p - c).norm();
  d /= static_cast<double>(pts.size());
  const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
  Eigen::Matrix3d T;
  T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return T;
}

} // namespace

std::optional<Eigen::Matrix3d>
fit_homography(const std::vector<Eigen::Vector2d> &model,
               const std::vector<Eigen::Vector2d> &image) {
  const size_t n = model.size();
  if (n < 4 || image.size() != n)
    return std::nullopt;
  const Eigen::Matrix3d Tm = normaliser(model), Ti = normaliser(image);
  // Normal equations of the DLT: the smallest eigenvector of A^T A (9x9,
  // fixed size) instead of an SVD of the 2n x 9 A. Normalised coordinates
  // keep A^T A well conditioned; this is called for every hypothesis.
  Eigen::Matrix<double, 9, 9> M = Eigen::Matrix<double, 9, 9>::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d m = Tm * model[i].homogeneous();
    const Eigen::Vector3d q = Ti * image[i].homogeneous();
    Eigen::Matrix<double, 9, 1> r1, r2;
    r1 << 0, 0, 0, -m, q.y() * m;
    r2 << m, 0, 0, 0, -q.x() * m;
    M.selfadjointView<Eigen::Lower>().rankUpdate(r1);
    M.selfadjointView<Eigen::Lower>().rankUpdate(r2);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(
      M.selfadjointView<Eigen::Lower>());
  if (es.info() != Eigen::Success)
    return std::nullopt;
  const Eigen::Matrix<double, 9, 1> h = es.eigenvectors().col(0);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d H = Ti.inverse() * Hn * Tm;
  if (!H.allFinite() || std::abs(H(2, 2)) < 1e-12)
    return std::nullopt;
  H /= H(2, 2);
  return H;
}

std::optional<Eigen::Matrix3d>
fit_affine(const std::vector<Eigen::Vector2d> &model,
           const std::vector<Eigen::Vector2d> &image) {
  const size_t n = model.size();
  if (n < 3 || image.size() != n)
    return std::nullopt;
  Eigen::MatrixXd A(n, 3);
  Eigen::MatrixXd B(n, 2);
  for (size_t i = 0; i < n; ++i) {
    A.row(i) << model[i].x(), model[i].y(), 1;
    B.row(i) << image[i].x(), image[i].y();
  }
  const Eigen::MatrixXd X = A.colPivHouseholderQr().solve(B);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H.topRows(2) = X.transpose();
  if (!H.allFinite() || std::abs(H.topLeftCorner<2, 2>().determinant()) < 1e-9)
    return std::nullopt;
  return H;
}

Eigen::Vector2d apply_homography(const Eigen::Matrix3d &H,
                                 const Eigen::Vector2d &p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  if (!(q.z() > 1e-12) && !(q.z() < -1e-12))
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return q.hnormalized();
}

double signed_area(const std::vector<Eigen::Vector2d> &poly) {
  double a = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto &p = poly[i], &q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

std::optional<std::array<Eigen::Vector2d, 3>>
target_axes_px(const TargetGeometry &geometry,
               const std::array<Eigen::Vector2d, TargetGeometry::kVertexCount>
                   &vertices_px,
               double length_mm) {
  const auto model = geometry.vertices_2d_mm();
  const auto H = fit_homography({model.begin(), model.end()},
                                {vertices_px.begin(), vertices_px.end()});
  if (!H)
    return std::nullopt;
  const std::array<Eigen::Vector2d, 3> axes{
      apply_homography(*H, {0, 0}), apply_homography(*H, {length_mm, 0}),
      apply_homography(*H, {0, length_mm})};
  for (const auto &p : axes)
    if (!p.allFinite())
      return std::nullopt;
  return axes;
}

} // namespace poscom
