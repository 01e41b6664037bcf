// Synthetic rigs and point sets shared by the stereo tests: seeded, so every
// figure a test asserts on is repeatable.
#pragma once

#include "poscom/core/detection.h"
#include "poscom/core/target.h"
#include "poscom/stereo/pinhole_model.h"

#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace poscom::test {

/// A converging pair: left camera at the origin looking along +z, right
/// camera `baseline_mm` along +x, turned to look at (0, 0, converge_mm).
inline PinholeStereo make_rig(double baseline_mm = 300, double f_px = 1500,
                              int width = 1280, int height = 1024,
                              double k1 = 0.0, double converge_mm = 1000) {
  PinholeStereo p;
  for (PinholeCamera *c : {&p.left, &p.right}) {
    c->width = width;
    c->height = height;
    c->K << f_px, 0, (width - 1) / 2.0, 0, f_px, (height - 1) / 2.0, 0, 0, 1;
    c->D << k1, 0.3 * k1 * k1, 0, 0, 0;
  }
  p.right.K(0, 0) *= 1.01; // two real cameras never match exactly
  p.right.K(0, 2) += 7;
  p.right.D[0] *= 0.9;
  const double yaw = std::atan2(baseline_mm, converge_mm);
  // Right camera centre C = (b, 0, 0), turned by yaw about y (toward the
  // left optical axis): X_right = R (X_left - C).
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(0.004, Eigen::Vector3d::UnitX()).toRotationMatrix();
  p.R = R;
  p.T = -R * Eigen::Vector3d(baseline_mm, 0, 0);
  return p;
}

/// Uniform points in an axis-aligned box.
inline std::vector<Eigen::Vector3d>
box_points(int n, Eigen::Vector3d lo, Eigen::Vector3d hi, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i)
    pts.emplace_back(lo.x() + u(rng) * (hi.x() - lo.x()),
                     lo.y() + u(rng) * (hi.y() - lo.y()),
                     lo.z() + u(rng) * (hi.z() - lo.z()));
  return pts;
}

/// The exact detection of a target at T_ref_target in `view` of `model`:
/// its 8 vertices and centre projected, labelled as the model's vertices,
/// or half a turn apart (as the detector may label the other view).
inline TargetDetection
projected_detection(const StereoModel &model, int view, int id,
                    const Eigen::Isometry3d &T_ref_target,
                    bool half_turn = false) {
  TargetDetection d;
  d.id = id;
  const auto v = TargetGeometry{}.vertices_mm();
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
    d.vertices_px[i] = *model.project(
        view, T_ref_target * v[half_turn ? TargetGeometry::kHalfTurn[i] : i]);
  d.center_px = *model.project(view, T_ref_target.translation());
  return d;
}

} // namespace poscom::test
