// Small SO(3)/SE(3) helpers for the workcell calibration: rotation vectors
// (rad), the half turn about the target's z axis, and the robot controllers'
// Euler conventions. Transforms follow lib/CONVENTIONS.md (T_a_b, mm).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace poscom {

/// exp: rotation vector (rad) -> rotation matrix.
Eigen::Matrix3d rotation_exp(const Eigen::Vector3d &w);
/// log: rotation matrix -> rotation vector (rad), |w| <= pi.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d &R);
/// Angle of a rotation (rad, [0, pi]).
double rotation_angle(const Eigen::Matrix3d &R);
/// Nearest rotation (SVD), for sums of rotations and rounded matrices.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d &M);

/// The two-stripe target's symmetry: a half turn about its z axis.
/// A pose in the other labelling is T_ref_target * half_turn_z().
Eigen::Isometry3d half_turn_z();

/// How a robot controller writes the flange orientation.
enum class RotationFormat { Quaternion, RotationVector, Kuka, Fanuc };

/// "quat", "rotvec", "kuka", "fanuc"; throws Error otherwise.
RotationFormat parse_rotation_format(const std::string &name);
/// CSV column names of the rotation (after x_mm,y_mm,z_mm).
std::vector<std::string> rotation_columns(RotationFormat f);
/// Values in the columns' order -> rotation. Quaternions are normalised
/// (throws Error when |q| is far from 1); KUKA A,B,C (deg): Rz(A) Ry(B) Rx(C);
/// FANUC W,P,R (deg): Rz(R) Ry(P) Rx(W); rotation vector in rad (UR).
Eigen::Matrix3d rotation_from_values(RotationFormat f,
                                     const std::vector<double> &v);
/// The inverse of rotation_from_values (for writing simulated files).
std::vector<double> rotation_to_values(RotationFormat f,
                                       const Eigen::Matrix3d &R);

} // namespace poscom
