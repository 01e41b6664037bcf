// Poses of one frame relative to one another (thesis figure 3.2): the
// end-effector target relative to the fixture target, the cameras relative
// to any target. Transforms follow lib/CONVENTIONS.md (T_a_b maps b -> a).
#pragma once

#include "poscom/core/pose.h"
#include "poscom/stereo/stereo_model.h"

#include <optional>

namespace poscom {

/// T_a_b: target `b` in the frame of target `a`; nullopt unless both were
/// located (the first instance of each id is used).
std::optional<Eigen::Isometry3d> relative_pose(const FramePoses &poses, int a,
                                               int b);

/// T_reference_left of a frame located with `model`: identity for
/// "left-camera", T_world_left when the rig was placed in a world frame,
/// the model's reference_from_left() for its own frame; nullopt for a
/// target reference (use relative_pose on a left-camera frame instead).
std::optional<Eigen::Isometry3d> reference_from_left(const FramePoses &poses,
                                                     const StereoModel &model);

/// T_model_reference: points of the frame's reference into the frame of
/// `model` (its reference_frame()), to project them; nullopt as
/// reference_from_left.
std::optional<Eigen::Isometry3d> model_from_reference(const FramePoses &poses,
                                                      const StereoModel &model);

/// T_target_left: the left camera in the frame of target `id`.
std::optional<Eigen::Isometry3d> left_camera_in_target(const FramePoses &poses,
                                                       const StereoModel &model,
                                                       int id);

} // namespace poscom
