// A closed-form start for A_i X = Y B_i (see handeye_model.h): the
// relative motions A_i^-1 A_j X = X B_i^-1 B_j give X (Park & Martin: the
// rotation vectors of the motions are aligned by Kabsch, then the
// translation by linear least squares), then Y averages A_i X B_i^-1.
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace poscom {

struct ClosedFormResult {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();
};

/// A and B of equal size >= 3; pairs rotating less than 1 deg are left out
/// (their axes are noise). Throws Error when no two pairs rotate.
ClosedFormResult closed_form_axyb(const std::vector<Eigen::Isometry3d> &A,
                                  const std::vector<Eigen::Isometry3d> &B);

/// Y = mean of A_i X B_i^-1 (rotation projected back onto SO(3)).
Eigen::Isometry3d average_y(const std::vector<Eigen::Isometry3d> &A,
                            const std::vector<Eigen::Isometry3d> &B,
                            const Eigen::Isometry3d &X);

} // namespace poscom
