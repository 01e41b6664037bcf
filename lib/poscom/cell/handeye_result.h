// RESULT.json of a hand-eye solve: the two transforms as 4x4 row-major
// matrices in mm (nested lists), named by the set-up (handeye_model.h), with
// their standard deviations, the per-station residuals and which stations
// were used. load_handeye_result reads back what other tools need.
#pragma once

#include "poscom/cell/handeye_solver.h"
#include "poscom/core/pose.h"
#include "poscom/stereo/locator.h"

#include <Eigen/Geometry>
#include <string>

namespace poscom {

/// `rig_frame`: the pose lines' "reference" (the rig's frame).
std::string handeye_result_json(const HandEyeResult &r, const HandEyeOptions &o,
                                const std::string &rig_frame);

struct HandEyeCalibration {
  HandEyeSetup setup = HandEyeSetup::EyeToHand;
  std::string rig_frame = "left-camera"; ///< the pose lines' reference
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();
};

/// Throws Error naming the file and field.
HandEyeCalibration load_handeye_result(const std::string &path);

/// Locator options for poses in the robot base: located in the result's
/// rig frame, then moved by T_base_rig (LocatorOptions::output_frame,
/// reference "base"). Eye-to-hand only (an eye-in-hand rig moves with the
/// flange: its base pose needs the robot's pose of the frame); throws Error
/// naming `source` otherwise.
void locate_in_base(LocatorOptions &lo, const HandEyeCalibration &c,
                    const std::string &source);

} // namespace poscom
