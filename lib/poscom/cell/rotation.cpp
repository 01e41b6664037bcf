#include "poscom/cell/rotation.h"

#include "poscom/core/error.h"

#include <Eigen/SVD>
#include <cmath>

namespace poscom {

namespace {
constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d euler_zyx(double z, double y, double x) {
  return (Eigen::AngleAxisd(z, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(y, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(x, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// R = Rz(z) Ry(y) Rx(x) -> (z, y, x), rad.
Eigen::Vector3d zyx_angles(const Eigen::Matrix3d &R) {
  const double y = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double z, x;
  if (std::abs(R(2, 0)) < 1 - 1e-12) {
    z = std::atan2(R(1, 0), R(0, 0));
    x = std::atan2(R(2, 1), R(2, 2));
  } else { // gimbal lock: only z - x (or z + x) is defined; put it in z
    z = std::atan2(-R(0, 1), R(1, 1));
    x = 0;
  }
  return {z, y, x};
}
} // namespace

Eigen::Matrix3d rotation_exp(const Eigen::Vector3d &w) {
  const double a = w.norm();
  if (a < 1e-300)
    return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d &R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

double rotation_angle(const Eigen::Matrix3d &R) {
  return Eigen::AngleAxisd(R).angle();
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d &M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU |
                                               Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) =
      (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Eigen::Isometry3d half_turn_z() {
  Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  H.linear() = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  return H;
}

RotationFormat parse_rotation_format(const std::string &name) {
  if (name == "quat")
    return RotationFormat::Quaternion;
  if (name == "rotvec")
    return RotationFormat::RotationVector;
  if (name == "kuka")
    return RotationFormat::Kuka;
  if (name == "fanuc")
    return RotationFormat::Fanuc;
  throw Error("rotation format '" + name +
              "' is not quat, rotvec, kuka or fanuc");
}

std::vector<std::string> rotation_columns(RotationFormat f) {
  switch (f) {
  case RotationFormat::Quaternion:
    return {"qw", "qx", "qy", "qz"};
  case RotationFormat::RotationVector:
    return {"rx", "ry", "rz"};
  case RotationFormat::Kuka:
    return {"a_deg", "b_deg", "c_deg"};
  case RotationFormat::Fanuc:
    return {"w_deg", "p_deg", "r_deg"};
  }
  return {};
}

Eigen::Matrix3d rotation_from_values(RotationFormat f,
                                     const std::vector<double> &v) {
  if (v.size() != rotation_columns(f).size())
    throw Error("rotation: wrong number of values");
  switch (f) {
  case RotationFormat::Quaternion: {
    const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    // Controllers print 4-6 digits; a norm off by more is a wrong column.
    if (std::abs(q.norm() - 1) > 1e-3)
      throw Error("quaternion (qw,qx,qy,qz) has norm " +
                  std::to_string(q.norm()) + ", not 1");
    return q.normalized().toRotationMatrix();
  }
  case RotationFormat::RotationVector:
    return rotation_exp({v[0], v[1], v[2]});
  case RotationFormat::Kuka:
    return euler_zyx(v[0] * kDeg, v[1] * kDeg, v[2] * kDeg);
  case RotationFormat::Fanuc:
    return euler_zyx(v[2] * kDeg, v[1] * kDeg, v[0] * kDeg);
  }
  return Eigen::Matrix3d::Identity();
}

std::vector<double> rotation_to_values(RotationFormat f,
                                       const Eigen::Matrix3d &R) {
  switch (f) {
  case RotationFormat::Quaternion: {
    const Eigen::Quaterniond q(R);
    return {q.w(), q.x(), q.y(), q.z()};
  }
  case RotationFormat::RotationVector: {
    const Eigen::Vector3d w = rotation_log(R);
    return {w.x(), w.y(), w.z()};
  }
  case RotationFormat::Kuka: {
    const Eigen::Vector3d a = zyx_angles(R) / kDeg;
    return {a[0], a[1], a[2]};
  }
  case RotationFormat::Fanuc: {
    const Eigen::Vector3d a = zyx_angles(R) / kDeg;
    return {a[2], a[1], a[0]};
  }
  }
  return {};
}

} // namespace poscom
