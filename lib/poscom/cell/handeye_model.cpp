#include "poscom/cell/handeye_model.h"

#include "poscom/cell/rotation.h"
#include "poscom/core/error.h"

namespace poscom {

HandEyeSetup parse_handeye_setup(const std::string &name) {
  if (name == "eye-to-hand")
    return HandEyeSetup::EyeToHand;
  if (name == "eye-in-hand")
    return HandEyeSetup::EyeInHand;
  throw Error("setup '" + name + "' is not eye-to-hand or eye-in-hand");
}

const char *handeye_setup_name(HandEyeSetup s) {
  return s == HandEyeSetup::EyeToHand ? "eye-to-hand" : "eye-in-hand";
}
const char *x_name(HandEyeSetup s) {
  return s == HandEyeSetup::EyeToHand ? "T_flange_target" : "T_flange_rig";
}
const char *y_name(HandEyeSetup s) {
  return s == HandEyeSetup::EyeToHand ? "T_base_rig" : "T_base_target";
}

Eigen::Isometry3d predict_rig_target(HandEyeSetup s, const Eigen::Isometry3d &A,
                                     const Eigen::Isometry3d &X,
                                     const Eigen::Isometry3d &Y) {
  return s == HandEyeSetup::EyeToHand ? Y.inverse() * A * X
                                      : X.inverse() * A.inverse() * Y;
}

Eigen::Isometry3d b_of(HandEyeSetup s, const Eigen::Isometry3d &M) {
  return s == HandEyeSetup::EyeToHand ? M : M.inverse();
}

Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d &measured,
                                       const Eigen::Isometry3d &predicted) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = measured.translation() - predicted.translation();
  e.tail<3>() =
      rotation_log(measured.linear() * predicted.linear().transpose());
  return e;
}

} // namespace poscom
