// One target seen by several rigs at one instant, all in the cell frame:
// their poses combined by their uncertainties, and a rig that disagrees
// with the others found and left out (docs/fusion.md).
//
// Each pose's covariance (the line's, from the pixel noise of its frame:
// 0.01-0.05 mm at 1 m) is widened by the rig's placement uncertainty
// (rig_sigma_mm, rig_sigma_deg), which is what really separates two rigs
// (tenths of a mm from a calibration or a world-map fit). The combination
// is the information-weighted mean on the pose manifold: position and a
// small rotation vector on the left in the cell frame, the order of the
// pose line's covariance, iterated to convergence.
#pragma once

#include "poscom/core/pose.h"

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace poscom {

struct PoseFusionOptions {
  /// Placement uncertainty of a rig in the cell, added to each pose's
  /// covariance (1 sigma per axis).
  double rig_sigma_mm = 0.2;
  double rig_sigma_deg = 0.05;
  /// A rig's pose farther than this from the other rigs' combined pose
  /// disagrees (a rig moved, or was calibrated wrongly).
  double max_disagreement_mm = 1.0;
  double max_disagreement_deg = 0.5;
};

/// One rig's pose of the target, at the instant of the fusion.
struct RigPose {
  std::string rig;
  TargetPose pose;
};

/// How far one rig's pose is from the combined pose of the other rigs.
struct RigOffset {
  std::string rig;
  double position_mm = 0.0;
  double rotation_deg = 0.0;
  /// Beyond PoseFusionOptions::max_disagreement_*.
  bool disagrees = false;
};

struct FusedTarget {
  /// The combined pose; its covariance is the combination's (pixel noise
  /// and rig placement together). Vertices are the rigs' measured
  /// vertices averaged in one labelling; rms_mm and reprojection_px the
  /// rigs' means; symmetry the labelling's origin ("marked" when any rig
  /// read the mark, else the labelling kept from `previous` or the first
  /// rig's).
  TargetPose pose;
  /// Rigs whose poses were combined, and those left out as disagreeing.
  std::vector<std::string> rigs, left_out;
  /// Every rig's offset from the others (all rigs, left-out ones too);
  /// empty when one rig saw the target.
  std::vector<RigOffset> offsets;
  /// False when two rigs disagree and no third tells which is right: the
  /// pose is their combination, and not to be trusted.
  bool consistent = true;
};

/// Combines the poses of one target (same id, same instant, one reference
/// frame); `previous`, when given, is the last fused rotation of this
/// target, whose labelling the result keeps (the half turn of the plain
/// target is chosen pose by pose to match it, or the first pose's).
/// Rigs are removed one at a time while three or more remain and the worst
/// one disagrees. Needs at least one pose.
FusedTarget fuse_target(const std::vector<RigPose> &poses,
                        const PoseFusionOptions &opts,
                        const std::optional<Eigen::Matrix3d> &previous = {});

/// The pose's rotation, or the rotation after a half turn about the target
/// normal, whichever is nearer `reference` (angle of R * reference^T).
bool nearer_after_half_turn(const Eigen::Matrix3d &R,
                            const Eigen::Matrix3d &reference);

} // namespace poscom
