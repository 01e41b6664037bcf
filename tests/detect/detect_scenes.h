// Seeded scenes for the detector tests: one camera looking at targets on
// cards, and matching of detections against the renderer's ground truth
// (vertices compared modulo the half turn of the symmetric target).
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/facing_pose.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace poscom::test {

inline double deg2rad(double d) { return d * M_PI / 180; }

/// 1280x1024, f = 1500 px; optional radial-tangential distortion.
inline PinholeCamera test_camera(bool distorted) {
  PinholeCamera c;
  c.width = 1280;
  c.height = 1024;
  c.K << 1500, 0, 639.7, 0, 1500.4, 511.2, 0, 0, 1;
  if (distorted)
    c.D << -0.05, 0.012, 0.0002, -0.0001, 0;
  return c;
}

/// Card pose facing the camera (target +z toward the camera), turned in
/// plane, then tilted about an in-plane axis at `tilt_axis_deg`.
inline Eigen::Isometry3d card_pose(const Eigen::Vector3d &pos_mm,
                                   double inplane_deg, double tilt_deg,
                                   double tilt_axis_deg) {
  const Eigen::Vector3d axis(std::cos(deg2rad(tilt_axis_deg)),
                             std::sin(deg2rad(tilt_axis_deg)), 0);
  Eigen::Isometry3d T = facing_pose(pos_mm, inplane_deg);
  T.linear() = Eigen::AngleAxisd(deg2rad(tilt_deg), axis) * T.linear();
  return T;
}

inline Scene one_camera_scene(const PinholeCamera &cam) {
  Scene s;
  RenderCamera rc;
  rc.intrinsics = cam;
  s.cameras = {rc};
  return s;
}

inline RenderTarget make_target(const CatalogEntry &e,
                                const Eigen::Isometry3d &pose,
                                double reflectance = 0.85) {
  RenderTarget t;
  t.id = e.id;
  t.ratio = e.ratio;
  t.geometry = e.geometry;
  t.card_reflectance = reflectance;
  t.T_world_target = pose;
  return t;
}

/// One truth target matched to a detection.
struct TruthMatch {
  bool found = false;
  int id = -1;
  /// detection - truth per vertex, in the labelling closest to the truth.
  std::array<Eigen::Vector2d, 8> error_px{};
  double max_error_px = 0;
  double ratio = 0;
};

inline TruthMatch match_truth(const TargetTruth &truth,
                              const ViewDetections &dets) {
  TruthMatch m;
  double best = 1e300;
  for (const auto &d : dets.targets) {
    if ((d.center_px - truth.center_px).norm() > 10)
      continue;
    for (int flip = 0; flip < 2; ++flip) {
      double ss = 0, mx = 0;
      std::array<Eigen::Vector2d, 8> err;
      for (int i = 0; i < 8; ++i) {
        const int j = flip ? TargetGeometry::kHalfTurn[i] : i;
        err[i] = d.vertices_px[j] - truth.vertices_px[i];
        ss += err[i].squaredNorm();
        mx = std::max(mx, err[i].norm());
      }
      if (ss < best) {
        best = ss;
        m.found = true;
        m.id = d.id;
        m.error_px = err;
        m.max_error_px = mx;
        m.ratio = d.ratio;
      }
    }
  }
  return m;
}

/// Detections that match no truth target (false or extra targets).
inline int unmatched_detections(const std::vector<TargetTruth> &truth,
                                const ViewDetections &dets) {
  int n = 0;
  for (const auto &d : dets.targets) {
    bool ok = false;
    for (const auto &t : truth)
      ok = ok || (d.center_px - t.center_px).norm() <= 10;
    n += !ok;
  }
  return n;
}

} // namespace poscom::test

namespace poscom::test {

/// Seven catalog targets on a 4-3 grid at random in-plane rotation and
/// tilt, distance in [z_min, z_max] mm, one camera.
inline Scene random_seven(const PinholeCamera &cam, std::mt19937_64 &rng,
                          double tilt_max_deg, double z_min, double z_max,
                          double reflectance = 0.85) {
  Scene s = one_camera_scene(cam);
  const Catalog cat = Catalog::thesis_default();
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<int> order = {0, 1, 2, 3, 4, 5, 6};
  std::shuffle(order.begin(), order.end(), rng);
  for (int i = 0; i < 7; ++i) {
    const double z = z_min + (z_max - z_min) * u(rng);
    // Grid cells in normalised coordinates, jittered a little.
    const double gx = (i < 4 ? -0.33 + 0.22 * i : -0.22 + 0.22 * (i - 4)) +
                      0.02 * (u(rng) - 0.5);
    const double gy = (i < 4 ? -0.15 : 0.17) + 0.02 * (u(rng) - 0.5);
    const double inplane = 360 * u(rng), tilt = tilt_max_deg * u(rng),
                 axis = 360 * u(rng);
    s.targets.push_back(make_target(
        cat.entries()[order[i]],
        card_pose({gx * z, gy * z, z}, inplane, tilt, axis), reflectance));
  }
  return s;
}

} // namespace poscom::test
