// The two workcell set-ups as one model. Per station i the robot reports
// A_i = T_base_flange and the rig measures M_i = T_rig_target; two fixed
// unknowns X (on the flange) and Y (in the base) tie them together:
//   eye-to-hand (rig fixed, target on the flange):
//     X = T_flange_target, Y = T_base_rig,   M_i = Y^-1 A_i X
//   eye-in-hand (rig on the flange, target fixed):
//     X = T_flange_rig,    Y = T_base_target, M_i = X^-1 A_i^-1 Y
// Both are A_i X = Y B_i (robot-world hand-eye) with B_i = M_i (eye-to-hand)
// or B_i = M_i^-1 (eye-in-hand).
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace poscom {

enum class HandEyeSetup { EyeToHand, EyeInHand };

/// "eye-to-hand" / "eye-in-hand"; throws Error otherwise.
HandEyeSetup parse_handeye_setup(const std::string &name);
const char *handeye_setup_name(HandEyeSetup s);
/// Names of X and Y in the result: "T_flange_target" / "T_base_rig" etc.
const char *x_name(HandEyeSetup s);
const char *y_name(HandEyeSetup s);

/// The predicted T_rig_target of a station.
Eigen::Isometry3d predict_rig_target(HandEyeSetup s,
                                     const Eigen::Isometry3d &T_base_flange,
                                     const Eigen::Isometry3d &X,
                                     const Eigen::Isometry3d &Y);

/// B_i of A_i X = Y B_i for a measured T_rig_target.
Eigen::Isometry3d b_of(HandEyeSetup s, const Eigen::Isometry3d &T_rig_target);

/// The 6-vector pose error of a measured against a predicted T_rig_target,
/// in the rig frame: position difference (mm) and rotation vector of
/// R_meas R_pred^T (rad).
Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d &measured,
                                       const Eigen::Isometry3d &predicted);

} // namespace poscom
