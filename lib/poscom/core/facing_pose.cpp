#include "poscom/core/facing_pose.h"

#include <cmath>

namespace poscom {

namespace {

double rad(double deg) { return deg * M_PI / 180; }

} // namespace

Eigen::Isometry3d facing_pose(const Eigen::Vector3d &position_mm,
                              double inplane_deg, double tilt_x_deg,
                              double tilt_y_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rad(tilt_y_deg), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rad(tilt_x_deg), Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(rad(inplane_deg), Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = position_mm;
  return T;
}

} // namespace poscom
