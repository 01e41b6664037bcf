// RESULT.json of a hand-eye solve: the two transforms as 4x4 row-major
// matrices in mm (nested lists), named by the set-up (handeye_model.h), with
// their standard deviations, the per-station residuals and which stations
// were used. load_handeye_result reads back what other tools need.
#pragma once

#include "poscom/cell/handeye_solver.h"

#include <Eigen/Geometry>
#include <string>

namespace poscom {

/// `rig_frame`: the pose lines' "reference" (the rig's frame).
std::string handeye_result_json(const HandEyeResult &r, const HandEyeOptions &o,
                                const std::string &rig_frame);

struct HandEyeCalibration {
  HandEyeSetup setup = HandEyeSetup::EyeToHand;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();
};

/// Throws Error naming the file and field.
HandEyeCalibration load_handeye_result(const std::string &path);

} // namespace poscom
