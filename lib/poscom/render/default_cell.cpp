#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/core/facing_pose.h"
#include "poscom/render/scene.h"

#include <cmath>

namespace poscom {

namespace {

double deg(double d) { return d * M_PI / 180; }

PinholeCamera cell_camera(double fx, double fy, double cx, double cy,
                          const Eigen::Matrix<double, 5, 1> &D) {
  PinholeCamera c;
  c.width = 1280;
  c.height = 1024;
  c.K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  c.D = D;
  return c;
}

} // namespace

Scene make_default_cell() {
  Scene s;
  RenderCamera left, right;
  Eigen::Matrix<double, 5, 1> d1, d2;
  d1 << -0.05, 0.012, 0.0002, -0.0001, 0;
  d2 << -0.048, 0.010, -0.0001, 0.0002, 0;
  left.intrinsics = cell_camera(1500, 1500.5, 641.3, 509.7, d1);
  right.intrinsics = cell_camera(1504, 1503.2, 636.9, 514.1, d2);
  // Right camera at x = +300 mm, turned about y so both optical axes meet
  // 1000 mm ahead of the left camera.
  const Eigen::Vector3d right_centre(300, 0, 0), converge(0, 0, 1000);
  const double yaw = std::atan2(right_centre.x() - converge.x(), converge.z());
  const Eigen::Matrix3d R_world_right =
      Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  right.T_cam_world.linear() = R_world_right.transpose();
  right.T_cam_world.translation() = -R_world_right.transpose() * right_centre;
  s.cameras = {left, right};

  // Seven cards in three rows across the common view, 900..1100 mm away.
  struct Place {
    Eigen::Vector3d p;
    double inplane, tilt_x, tilt_y;
  };
  const Place places[7] = {
      {{-250, -200, 960}, 15, 20, -10}, {{0, -215, 1060}, -30, -15, 25},
      {{245, -195, 920}, 60, 10, 28},   {{-140, 5, 1090}, 90, -25, 5},
      {{130, 0, 1000}, -5, 0, -20},     {{-230, 210, 940}, 130, 15, 18},
      {{215, 205, 1040}, -70, -10, -28}};
  const Catalog catalog = Catalog::thesis_default();
  for (size_t i = 0; i < catalog.size(); ++i) {
    const CatalogEntry &e = catalog.entries()[i];
    RenderTarget t;
    t.id = e.id;
    t.ratio = e.ratio;
    t.geometry = e.geometry;
    const Place &p = places[i];
    t.T_world_target = facing_pose(p.p, p.inplane, p.tilt_x, p.tilt_y);
    s.targets.push_back(t);
  }
  return s;
}

Scene cell_at_frame(const Scene &base, int frame) {
  if (frame < 0)
    throw Error("cell_at_frame: frame: must be >= 0");
  Scene s = base;
  s.conditions.seed = base.conditions.seed + uint64_t(frame);
  const double f = frame;
  auto wave = [f](double period) { return std::sin(2 * M_PI * f / period); };
  for (RenderTarget &t : s.targets) {
    if (t.id != kEffectorTargetId)
      continue;
    const Eigen::Vector3d offset(40 * wave(60), 25 * wave(75), 30 * wave(90));
    // Turn about the card's own axes: in-plane about z, tilt about y.
    const Eigen::Matrix3d turn =
        (Eigen::AngleAxisd(deg(8 * wave(70)), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(deg(12 * wave(80)), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    t.T_world_target.translation() += offset;
    t.T_world_target.linear() = t.T_world_target.linear() * turn;
  }
  return s;
}

Eigen::Isometry3d right_from_left(const Scene &scene) {
  if (scene.cameras.size() < 2)
    throw Error("scene: cameras: need two for a stereo rig");
  return scene.cameras[1].T_cam_world * scene.cameras[0].T_cam_world.inverse();
}

} // namespace poscom
