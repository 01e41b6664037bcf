#include "poscom/stereo/relative_poses.h"

#include "poscom/core/reference_frame.h"

namespace poscom {

namespace {

const TargetPose *find(const FramePoses &p, int id) {
  for (const auto &t : p.targets)
    if (t.id == id)
      return &t;
  return nullptr;
}

} // namespace

std::optional<Eigen::Isometry3d> relative_pose(const FramePoses &poses, int a,
                                               int b) {
  const TargetPose *pa = find(poses, a), *pb = find(poses, b);
  if (!pa || !pb)
    return std::nullopt;
  return pa->T_ref_target.inverse() * pb->T_ref_target;
}

std::optional<Eigen::Isometry3d> reference_from_left(const FramePoses &poses,
                                                     const StereoModel &model) {
  const auto frame = published_reference_frame(poses.reference);
  if (frame && frame->kind == FrameKind::kLeftCamera)
    return Eigen::Isometry3d::Identity();
  if (poses.T_world_left)
    return *poses.T_world_left;
  if (poses.reference == model.reference_frame())
    return model.reference_from_left();
  return std::nullopt;
}

std::optional<Eigen::Isometry3d> left_camera_in_target(const FramePoses &poses,
                                                       const StereoModel &model,
                                                       int id) {
  const TargetPose *p = find(poses, id);
  const auto T_ref_left = reference_from_left(poses, model);
  if (!p || !T_ref_left)
    return std::nullopt;
  return p->T_ref_target.inverse() * *T_ref_left;
}

std::optional<Eigen::Isometry3d>
model_from_reference(const FramePoses &poses, const StereoModel &model) {
  const auto T_ref_left = reference_from_left(poses, model);
  if (!T_ref_left)
    return std::nullopt;
  return model.reference_from_left() * T_ref_left->inverse();
}

} // namespace poscom
