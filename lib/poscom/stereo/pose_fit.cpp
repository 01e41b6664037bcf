#include "poscom/stereo/pose_fit.h"

#include <Eigen/Dense>
#include <cmath>

namespace poscom {

std::optional<Eigen::Isometry3d>
fit_rigid(const std::vector<Eigen::Vector3d> &model,
          const std::vector<Eigen::Vector3d> &measured, double *rms_mm) {
  const size_t n = model.size();
  if (n < 3 || measured.size() != n)
    return std::nullopt;
  Eigen::Vector3d cm = Eigen::Vector3d::Zero(), cs = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    cm += model[i];
    cs += measured[i];
  }
  cm /= double(n);
  cs /= double(n);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i)
    H += (model[i] - cm) * (measured[i] - cs).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU |
                                               Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s[1] > 1e-9 * std::max(1.0, s[0])))
    return std::nullopt; // collinear: rotation about the line is free
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0)
    D(2, 2) = -1; // a reflection fits better; take the nearest rotation
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  T.translation() = cs - T.linear() * cm;
  if (rms_mm) {
    double ss = 0;
    for (size_t i = 0; i < n; ++i)
      ss += (T * model[i] - measured[i]).squaredNorm();
    *rms_mm = std::sqrt(ss / double(n));
  }
  return T;
}

std::optional<double> reprojection_rms_px(
    const StereoModel &model, const std::vector<Eigen::Vector3d> &points_target,
    const std::vector<Eigen::Vector2d> &px_left,
    const std::vector<Eigen::Vector2d> &px_right, const Eigen::Isometry3d &T) {
  double ss = 0;
  for (size_t i = 0; i < points_target.size(); ++i) {
    const Eigen::Vector3d X = T * points_target[i];
    const auto a = model.project(0, X), b = model.project(1, X);
    if (!a || !b)
      return std::nullopt;
    ss += (*a - px_left[i]).squaredNorm() + (*b - px_right[i]).squaredNorm();
  }
  return std::sqrt(ss / (2.0 * double(points_target.size())));
}

namespace {

// Jacobian (2x3) of project(view, .) at X by central differences.
bool project_jacobian(const StereoModel &model, int view,
                      const Eigen::Vector3d &X, Eigen::Vector2d &p,
                      Eigen::Matrix<double, 2, 3> &J) {
  const auto p0 = model.project(view, X);
  if (!p0)
    return false;
  p = *p0;
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-4 * std::max(1.0, std::abs(X[k]) * 1e-3);
    Eigen::Vector3d a = X, b = X;
    a[k] += h;
    b[k] -= h;
    const auto pa = model.project(view, a), pb = model.project(view, b);
    if (!pa || !pb)
      return false;
    J.col(k) = (*pa - *pb) / (2 * h);
  }
  return true;
}

Eigen::Matrix3d skew(const Eigen::Vector3d &v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// Normal equations of the reprojection error at T in the parameters
/// (w, t): a rotation w about the centre c = T.translation() and a
/// translation t of it, X' = exp(w)(X - c) + c + t, so rotation and
/// translation stay decoupled far from the origin.
struct NormalEquations {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  double ss = 0; ///< sum of squared residuals (px^2)
};

std::optional<NormalEquations> normal_equations(
    const StereoModel &model, const std::vector<Eigen::Vector3d> &points_target,
    const std::vector<Eigen::Vector2d> *px[2], const Eigen::Isometry3d &T) {
  NormalEquations ne;
  const Eigen::Vector3d c = T.translation();
  for (size_t i = 0; i < points_target.size(); ++i) {
    const Eigen::Vector3d X = T * points_target[i];
    Eigen::Matrix<double, 3, 6> dX;
    dX.leftCols<3>() = -skew(X - c);
    dX.rightCols<3>().setIdentity();
    for (int v = 0; v < 2; ++v) {
      Eigen::Vector2d p;
      Eigen::Matrix<double, 2, 3> Jp;
      if (!project_jacobian(model, v, X, p, Jp))
        return std::nullopt;
      const Eigen::Matrix<double, 2, 6> J = Jp * dX;
      const Eigen::Vector2d r = p - (*px[v])[i];
      ne.H += J.transpose() * J;
      ne.g += J.transpose() * r;
      ne.ss += r.squaredNorm();
    }
  }
  return ne;
}

} // namespace

std::optional<double> refine_pose_reprojection(
    const StereoModel &model, const std::vector<Eigen::Vector3d> &points_target,
    const std::vector<Eigen::Vector2d> &px_left,
    const std::vector<Eigen::Vector2d> &px_right,
    Eigen::Isometry3d &T_ref_target, const PoseRefineOptions &opts) {
  Eigen::Isometry3d T = T_ref_target;
  const std::vector<Eigen::Vector2d> *px[2] = {&px_left, &px_right};
  for (int it = 0; it < opts.iterations; ++it) {
    const Eigen::Vector3d c = T.translation();
    const auto ne = normal_equations(model, points_target, px, T);
    if (!ne)
      return std::nullopt;
    const Eigen::Matrix<double, 6, 6> &H = ne->H;
    const Eigen::Matrix<double, 6, 1> &g = ne->g;
    const Eigen::Matrix<double, 6, 1> step = H.ldlt().solve(-g);
    if (!step.allFinite())
      return std::nullopt;
    const Eigen::Vector3d w = step.head<3>();
    const Eigen::Matrix3d dR =
        w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).matrix()
                     : Eigen::Matrix3d::Identity();
    Eigen::Isometry3d Tn = Eigen::Isometry3d::Identity();
    Tn.linear() = dR * T.linear();
    Tn.translation() = c + step.tail<3>();
    T = Tn;
    if (step.norm() < opts.step_tolerance)
      break;
  }
  const auto rms =
      reprojection_rms_px(model, points_target, px_left, px_right, T);
  if (rms)
    T_ref_target = T;
  return rms;
}

std::optional<Eigen::Matrix<double, 6, 6>> pose_covariance(
    const StereoModel &model, const std::vector<Eigen::Vector3d> &points_target,
    const std::vector<Eigen::Vector2d> &px_left,
    const std::vector<Eigen::Vector2d> &px_right, const Eigen::Isometry3d &T) {
  const std::vector<Eigen::Vector2d> *px[2] = {&px_left, &px_right};
  const size_t n = points_target.size();
  if (n < 3 || px_left.size() != n || px_right.size() != n)
    return std::nullopt;
  // The parameters of refine_pose_reprojection: (w, t) about the centre.
  const auto ne = normal_equations(model, points_target, px, T);
  if (!ne)
    return std::nullopt;
  const Eigen::Matrix<double, 6, 6> &H = ne->H;
  const double ss = ne->ss;
  const double sigma2 = ss / double(4 * n - 6);
  Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(H);
  if (!lu.isInvertible() || !std::isfinite(sigma2))
    return std::nullopt;
  const Eigen::Matrix<double, 6, 6> C_wt = sigma2 * lu.inverse();
  // Reorder (w, t) -> (t, w).
  Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Zero();
  P.topRightCorner<3, 3>().setIdentity();
  P.bottomLeftCorner<3, 3>().setIdentity();
  const Eigen::Matrix<double, 6, 6> C = P * C_wt * P.transpose();
  if (!C.allFinite())
    return std::nullopt;
  return C;
}

double in_plane_angle_deg(const Eigen::Vector3d &p1,
                          const Eigen::Vector3d &p2) {
  return std::atan2(p2.y() - p1.y(), p2.x() - p1.x()) * 180.0 / M_PI;
}

} // namespace poscom
