// Small scenes shared by the renderer tests.
#pragma once

#include "poscom/core/facing_pose.h"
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
