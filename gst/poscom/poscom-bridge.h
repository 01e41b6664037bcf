// Conversions between libposcom's C++ types and the plain C structs of the
// metas. Internal to the project (not installed): the metadata library and
// the plugin each link their own copy, with hidden visibility.
#pragma once

#include <gst/poscom/poscom.h>

#include "poscom/core/detection.h"
#include "poscom/core/pose.h"

#include <vector>

namespace poscom::gstbridge {

GstPoscomTarget to_c(const TargetDetection &t);
std::vector<GstPoscomTarget> to_c_targets(const ViewDetections &dets);
/// Every list of a ViewDetections as C arrays, and the C struct that
/// borrows them (valid while this object lives and is not changed).
struct CViewDetections {
  std::vector<GstPoscomTarget> targets, unidentified, saturated;
  GstPoscomViewDetections borrowed(GstPoscomView view, int width,
                                   int height) const;
};
CViewDetections to_c_view(const ViewDetections &dets);
/// All three lists.
ViewDetections from_c(const GstPoscomViewDetections &dets);

GstPoscomPose to_c(const TargetPose &p);
std::vector<GstPoscomPose> to_c_poses(const FramePoses &poses);
/// The poses of a meta; the rig pose becomes T_world_left.
FramePoses from_c(const GstPoscomPoseMeta &meta);

/// Row-major 3x3 + translation -> isometry, and back.
Eigen::Isometry3d isometry_from_c(const gdouble position_mm[3],
                                  const gdouble rotation[9]);
void isometry_to_c(const Eigen::Isometry3d &T, gdouble position_mm[3],
                   gdouble rotation[9]);

} // namespace poscom::gstbridge
