// Several rigs around one cell (scene.h, cell_seen_by_rig).
#include "poscom/core/error.h"
#include "poscom/render/scene.h"

#include <cmath>

namespace poscom {

Scene cell_seen_by_rig(const Scene &cell, double yaw_deg,
                       const Eigen::Vector3d &shift_mm,
                       const Eigen::Vector3d &pivot_mm) {
  if (!std::isfinite(yaw_deg) || !shift_mm.allFinite() || !pivot_mm.allFinite())
    throw Error("cell_seen_by_rig: yaw and positions must be finite");
  // M moves the rig in the world: T_world_cam' = M * T_world_cam.
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.translate(pivot_mm + shift_mm);
  M.rotate(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()));
  M.translate(-pivot_mm);
  Scene s = cell;
  for (RenderCamera &c : s.cameras)
    c.T_cam_world = c.T_cam_world * M.inverse();
  return s;
}

} // namespace poscom
