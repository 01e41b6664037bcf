// Small scenes shared by the renderer tests.
#pragma once

#include "poscom/render/scene.h"

#include <Eigen/Geometry>
#include <cmath>

namespace poscom::test {

inline double deg(double d) { return d * M_PI / 180; }

/// One 1280x1024 camera at the world origin, f = 1500 px.
inline RenderCamera test_camera(double k1 = 0.0) {
  RenderCamera c;
  c.intrinsics.width = 1280;
  c.intrinsics.height = 1024;
  c.intrinsics.K << 1500, 0, 640.3, 0, 1498, 511.6, 0, 0, 1;
  c.intrinsics.D << k1, k1 == 0 ? 0 : 0.02, 0, 0, 0;
  return c;
}

/// Card facing the camera at `p`, turned in-plane, tilted about x and y.
inline Eigen::Isometry3d facing_pose(const Eigen::Vector3d &p,
                                     double inplane_deg, double tilt_x_deg = 0,
                                     double tilt_y_deg = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(deg(tilt_y_deg), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(deg(tilt_x_deg), Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(deg(inplane_deg), Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

inline RenderTarget test_target(int id, double ratio,
                                const Eigen::Isometry3d &T) {
  RenderTarget t;
  t.id = id;
  t.ratio = ratio;
  t.T_world_target = T;
  return t;
}

/// Noise-free, blur-free, linear 16-bit conditions.
inline RenderConditions clean_conditions() {
  RenderConditions c;
  c.bit_depth = 16;
  return c;
}

} // namespace poscom::test
