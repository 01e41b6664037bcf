#include "poscom/cell/closed_form.h"

#include "poscom/cell/rotation.h"
#include "poscom/core/error.h"

#include <Eigen/Dense>
#include <cmath>

namespace poscom {

Eigen::Isometry3d average_y(const std::vector<Eigen::Isometry3d> &A,
                            const std::vector<Eigen::Isometry3d> &B,
                            const Eigen::Isometry3d &X) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < A.size(); ++i)
    sum += (A[i] * X * B[i].inverse()).linear();
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();
  Y.linear() = nearest_rotation(sum);
  for (size_t i = 0; i < A.size(); ++i)
    t += (A[i] * X).translation() - Y.linear() * B[i].translation();
  Y.translation() = t / double(A.size());
  return Y;
}

ClosedFormResult closed_form_axyb(const std::vector<Eigen::Isometry3d> &A,
                                  const std::vector<Eigen::Isometry3d> &B) {
  const double min_angle = M_PI / 180;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Isometry3d> Ar, Br;
  for (size_t i = 0; i < A.size(); ++i)
    for (size_t j = i + 1; j < A.size(); ++j) {
      const Eigen::Isometry3d a = A[i].inverse() * A[j];
      const Eigen::Isometry3d b = B[i].inverse() * B[j];
      const Eigen::Vector3d alpha = rotation_log(a.linear());
      const Eigen::Vector3d beta = rotation_log(b.linear());
      if (alpha.norm() < min_angle || beta.norm() < min_angle)
        continue;
      H += beta * alpha.transpose(); // alpha = R_X beta
      Ar.push_back(a);
      Br.push_back(b);
    }
  if (Ar.size() < 2)
    throw Error("hand-eye: fewer than two station pairs rotate by 1 deg or "
                "more; nothing to solve from");
  ClosedFormResult r;
  r.X.linear() = nearest_rotation(H.transpose());
  // (R_a - I) t_X = R_X t_b - t_a, all pairs stacked.
  Eigen::MatrixXd M(3 * Ar.size(), 3);
  Eigen::VectorXd v(3 * Ar.size());
  for (size_t k = 0; k < Ar.size(); ++k) {
    M.block<3, 3>(3 * k, 0) = Ar[k].linear() - Eigen::Matrix3d::Identity();
    v.segment<3>(3 * k) =
        r.X.linear() * Br[k].translation() - Ar[k].translation();
  }
  r.X.translation() = M.colPivHouseholderQr().solve(v);
  r.Y = average_y(A, B, r.X);
  return r;
}

} // namespace poscom
