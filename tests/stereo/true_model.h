// The pinhole stereo model a rendered scene was made with: the reference
// the calibration and end-to-end tests compare against.
#pragma once

#include "poscom/render/scene.h"
#include "poscom/stereo/pinhole_model.h"

#include <memory>

namespace poscom::test {

/// The scene's two cameras as a pinhole rig (reference: the left camera).
inline PinholeStereo true_rig(const Scene &s) {
  PinholeStereo p;
  p.left = s.cameras[0].intrinsics;
  p.right = s.cameras[1].intrinsics;
  const Eigen::Isometry3d T = right_from_left(s);
  p.R = T.linear();
  p.T = T.translation();
  return p;
}

inline std::shared_ptr<const StereoModel> true_model(const Scene &s) {
  return std::make_shared<PinholeStereoModel>(true_rig(s));
}

} // namespace poscom::test
