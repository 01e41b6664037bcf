// 6-DoF results for one stereo frame: docs/json-lines.md,
// "Poses". Transforms follow lib/CONVENTIONS.md: T_a_b maps
// points of frame b into frame a; millimetres.
#pragma once

#include "poscom/core/target.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace poscom {

inline std::array<Eigen::Vector3d, TargetGeometry::kVertexCount>
zero_vertices_mm() {
  std::array<Eigen::Vector3d, TargetGeometry::kVertexCount> v;
  for (Eigen::Vector3d &x : v)
    x.setZero();
  return v;
}

/// Pose of one target in the reference frame.
struct TargetPose {
  int id = -1;
  /// T_reference_target: translation is the target centre P0.
  Eigen::Isometry3d T_ref_target = Eigen::Isometry3d::Identity();
  /// The 8 triangulated vertices in the reference frame, contract order.
  /// Zero until set: Eigen leaves a default vector uninitialised, and a
  /// pose line without vertices must not carry garbage into a fusion.
  std::array<Eigen::Vector3d, TargetGeometry::kVertexCount> vertices_mm =
      zero_vertices_mm();
  /// The thesis's in-plane angle (5.3): direction of the line P1 -> P2
  /// (v0 -> v5) in the reference x-y plane, degrees.
  double angle_deg = 0.0;
  /// RMS distance of the triangulated vertices from the fitted model (mm).
  double rms_mm = 0.0;
  /// RMS reprojection error of the fitted model in both views (px).
  double reprojection_px = 0.0;
  /// How the half-turn symmetry of the plain target was resolved.
  std::string symmetry = "yaw-mod-180";
  /// Covariance of the pose from the fit's own residuals (pose_fit.h,
  /// pose_covariance): order x, y, z (mm, the target centre), rx, ry, rz
  /// (rad, a small rotation R' = exp([r]x) R in the reference frame), as
  /// ROS PoseWithCovariance. Not the calibration's uncertainty.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;

  Eigen::Vector3d position_mm() const { return T_ref_target.translation(); }
  Eigen::Matrix3d rotation() const { return T_ref_target.linear(); }
  /// The rotation as a unit quaternion with w >= 0.
  Eigen::Quaterniond quaternion() const {
    Eigen::Quaterniond q(rotation());
    q.normalize();
    if (q.w() < 0)
      q.coeffs() = -q.coeffs();
    return q;
  }
};

/// The pose in another frame: T_new_target = T_new_old * T_old_target, the
/// vertices moved and the covariance turned with it (the angle is the
/// caller's: it depends on the new frame's x-y plane).
inline void move_pose(TargetPose &p, const Eigen::Isometry3d &T_new_old) {
  p.T_ref_target = T_new_old * p.T_ref_target;
  for (auto &v : p.vertices_mm)
    v = T_new_old * v;
  if (p.covariance) {
    Eigen::Matrix<double, 6, 6> B = Eigen::Matrix<double, 6, 6>::Zero();
    B.topLeftCorner<3, 3>() = T_new_old.linear();
    B.bottomRightCorner<3, 3>() = T_new_old.linear();
    p.covariance = B * *p.covariance * B.transpose();
  }
}

/// A target paired in both views whose pose was not published, and why
/// (the names of poscom::LocateRejection: "unknown-id", "triangulation",
/// "triangulation-residual", "rms", "reprojection", "vertex-reprojection",
/// "non-finite").
struct RejectedTarget {
  int id = -1;
  std::string reason;
};

/// All poses of one stereo frame.
struct FramePoses {
  /// "left-camera", "world" or "target:<id>".
  std::string reference = "left-camera";
  /// The rig's name (rig_name_problem() holds for it); empty: unnamed.
  std::string rig;
  std::vector<TargetPose> targets;
  /// Paired targets that failed the Locator's checks (not in `targets`).
  std::vector<RejectedTarget> rejected;
  /// T_world_left when a world map placed the rig in the cell.
  std::optional<Eigen::Isometry3d> T_world_left;
};

/// Every pose of the frame moved into a frame fixed to its reference
/// (T_new_old; the robot base of a hand-eye result), named `reference`. The
/// in-plane angle (the target's x axis) is measured in the new x-y plane,
/// the symmetry says in which frame its rule was applied;
/// T_world_left becomes the left camera in the new frame when the old
/// reference was the left camera or the world, and is dropped otherwise.
inline void move_frame_poses(FramePoses &poses,
                             const Eigen::Isometry3d &T_new_old,
                             const std::string &reference) {
  for (auto &t : poses.targets) {
    move_pose(t, T_new_old);
    const Eigen::Vector3d d = t.T_ref_target.linear().col(0);
    t.angle_deg = std::atan2(d.y(), d.x()) * 180 / M_PI;
    // The half-turn rule was applied in the old frame: say which.
    t.symmetry += " (in " + poses.reference + ")";
  }
  if (poses.reference == "left-camera")
    poses.T_world_left = T_new_old;
  else if (poses.reference == "world" && poses.T_world_left)
    poses.T_world_left = T_new_old * *poses.T_world_left;
  else
    poses.T_world_left.reset();
  poses.reference = reference;
}

} // namespace poscom
