#include "poscom/stereo/camera_fit.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

namespace poscom {

std::optional<Eigen::VectorXd>
reprojection_residuals(const CameraFunction &fn, const Eigen::VectorXd &theta,
                       const std::vector<Eigen::Vector3d> &X,
                       const std::vector<Eigen::Vector2d> &px) {
  Eigen::VectorXd r(2 * X.size());
  for (size_t i = 0; i < X.size(); ++i) {
    const auto p = fn(theta, X[i]);
    if (!p)
      return std::nullopt;
    r.segment<2>(2 * long(i)) = *p - px[i];
  }
  return r;
}

std::optional<Eigen::MatrixXd>
residual_jacobian(const CameraFunction &fn, const Eigen::VectorXd &theta,
                  const std::vector<Eigen::Vector3d> &X,
                  const std::vector<Eigen::Vector2d> &px) {
  Eigen::MatrixXd J(2 * X.size(), theta.size());
  for (long k = 0; k < theta.size(); ++k) {
    const double h = 1e-6 * std::max(1e-2, std::abs(theta[k]));
    Eigen::VectorXd a = theta, b = theta;
    a[k] += h;
    b[k] -= h;
    const auto ra = reprojection_residuals(fn, a, X, px);
    const auto rb = reprojection_residuals(fn, b, X, px);
    if (!ra || !rb)
      return std::nullopt;
    J.col(k) = (*ra - *rb) / (2 * h);
  }
  return J;
}

bool levenberg_marquardt(const CameraFunction &fn, Eigen::VectorXd &theta,
                         const std::vector<Eigen::Vector3d> &X,
                         const std::vector<Eigen::Vector2d> &px,
                         const LmOptions &opts, LmStats *stats) {
  auto r = reprojection_residuals(fn, theta, X, px);
  if (!r)
    return false;
  const double n = double(r->size()) / 2;
  double cost = r->squaredNorm();
  LmStats st;
  st.initial_rms_px = std::sqrt(cost / n);
  double lambda = 1e-3;
  for (int it = 0; it < opts.max_iterations; ++it) {
    const auto J = residual_jacobian(fn, theta, X, px);
    if (!J)
      break;
    const Eigen::MatrixXd H = J->transpose() * *J;
    const Eigen::VectorXd g = J->transpose() * *r;
    bool improved = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Eigen::MatrixXd A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      const Eigen::VectorXd cand = theta + step;
      const auto rc = step.allFinite() ? reprojection_residuals(fn, cand, X, px)
                                       : std::nullopt;
      if (rc && rc->squaredNorm() < cost) {
        const double drop = (cost - rc->squaredNorm()) / cost;
        theta = cand;
        *r = *rc;
        cost = rc->squaredNorm();
        lambda = std::max(lambda / 3, 1e-12);
        improved = true;
        if (drop < opts.relative_tolerance)
          it = opts.max_iterations; // converged
      } else {
        lambda *= 4;
      }
    }
    st.iterations = it + 1;
    if (opts.progress) {
      char line[160];
      std::snprintf(line, sizeof line, "%s: LM iteration %d rms %.5f px",
                    opts.label.c_str(), std::min(st.iterations, 999),
                    std::sqrt(cost / n));
      opts.progress(line);
    }
    if (!improved)
      break;
  }
  st.final_rms_px = std::sqrt(cost / n);
  if (stats)
    *stats = st;
  return true;
}

Eigen::MatrixXd parameter_covariance(const CameraFunction &fn,
                                     const Eigen::VectorXd &theta,
                                     const std::vector<Eigen::Vector3d> &X,
                                     const std::vector<Eigen::Vector2d> &px) {
  const auto r = reprojection_residuals(fn, theta, X, px);
  const auto J = residual_jacobian(fn, theta, X, px);
  const long p = theta.size();
  if (!r || !J || r->size() <= p)
    return Eigen::MatrixXd::Zero(p, p);
  const double sigma2 = r->squaredNorm() / double(r->size() - p);
  const Eigen::MatrixXd H = J->transpose() * *J;
  // Scale to unit diagonal before inverting: parameters span many decades.
  const Eigen::VectorXd s =
      H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Hs = s.asDiagonal() * H * s.asDiagonal();
  const Eigen::MatrixXd Hi =
      Hs.completeOrthogonalDecomposition().pseudoInverse();
  return sigma2 * (s.asDiagonal() * Hi * s.asDiagonal());
}

} // namespace poscom
