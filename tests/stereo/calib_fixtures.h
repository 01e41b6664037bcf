// Correspondences for calibration tests: world points projected through a
// distorted pinhole rig, with seeded Gaussian pixel noise.
#pragma once

#include "poscom/stereo/correspondences.h"
#include "stereo_fixtures.h"

namespace poscom::test {

/// Points of `box` visible in both views of `rig` (world = left camera).
inline std::vector<Correspondence>
project_points(const PinholeStereoModel &rig,
               const std::vector<Eigen::Vector3d> &pts, double sigma_px,
               uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma_px);
  std::vector<Correspondence> out;
  for (const auto &X : pts) {
    Correspondence c;
    c.world_mm = X;
    bool ok = true;
    for (int v = 0; v < 2; ++v) {
      const auto p = rig.project(v, X);
      ok = ok && p && p->x() > 2 && p->y() > 2 &&
           p->x() < rig.image_width() - 3 && p->y() < rig.image_height() - 3;
      if (ok)
        c.px[v] = *p;
    }
    if (!ok)
      continue;
    for (int v = 0; v < 2; ++v)
      c.px[v] += Eigen::Vector2d(noise(rng), noise(rng));
    out.push_back(c);
  }
  return out;
}

} // namespace poscom::test
