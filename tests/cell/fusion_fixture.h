// Rigs watching the default cell from different sides (render/scene.h,
// cell_seen_by_rig), their frames detected and located by the library in
// the cell ("world") frame. Shared by the fusion tests and bench_fuse.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/pose.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_model.h"
#include "stereo/true_model.h"

#include <memory>
#include <string>

namespace poscom::test {

/// The default cell, noise 1 DN and blur 0.6 px (noise seed `seed`), seen
/// by a rig turned `yaw_deg` about the cell's middle.
inline Scene rig_scene(double yaw_deg, uint64_t seed) {
  Scene cell = make_default_cell();
  cell.conditions.read_noise_dn = 1.0;
  cell.conditions.blur_sigma_px = 0.6;
  cell.conditions.seed = seed;
  return cell_seen_by_rig(cell, yaw_deg);
}

/// The rig's poses in the cell frame, named `name`, its placement
/// (world_from_left) shifted by `shift_mm`: a rig whose calibration puts it
/// elsewhere than it is.
inline FramePoses locate_rig(const Scene &s, const std::string &name,
                             const Eigen::Vector3d &shift_mm = {0, 0, 0}) {
  PinholeStereo p = true_rig(s);
  Eigen::Isometry3d T_world_left = s.cameras[0].T_cam_world.inverse();
  T_world_left.pretranslate(shift_mm);
  p.world_from_left = T_world_left;
  ViewDetections det[2];
  for (int v = 0; v < 2; ++v) {
    DetectorOptions o;
    o.camera = s.cameras[v].intrinsics;
    det[v] =
        Detector(Catalog::thesis_default(), o).detect(render_view(s, v).image);
  }
  FramePoses poses = Locator(std::make_shared<PinholeStereoModel>(p),
                             Catalog::thesis_default())
                         .locate(det[0], det[1]);
  poses.rig = name;
  return poses;
}

} // namespace poscom::test
