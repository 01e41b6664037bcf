// The reprojection mode of the hand-eye solve: at each station the rig's
// two cameras saw the target's 8 vertices, and the solve compares those
// pixels with the vertices placed by the predicted T_rig_target through the
// stereo calibration. A pose is a fit of the same pixels, so this uses what
// the rig measured directly: depth and the in-plane rotation weigh as the
// cameras determine them, not as a pose-level sigma assumes.
#pragma once

#include "poscom/cell/station_files.h"
#include "poscom/core/catalog.h"
#include "poscom/stereo/stereo_model.h"

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace poscom {

/// The stereo calibration of the rig and where its frame is: the model
/// projects points given in its own frame (StereoModel::reference_frame),
/// the poses are in the rig frame of the pose lines.
struct RigCameras {
  const StereoModel *model = nullptr;
  Eigen::Isometry3d T_model_rig = Eigen::Isometry3d::Identity();
};

/// The pixels of the station's points placed by T_rig_target (in the
/// station's labelling): left x, y then right x, y per point (4n values);
/// nullopt when a point does not project.
std::optional<Eigen::VectorXd> station_pixels(const RigCameras &rig,
                                              const StationViews &v,
                                              const Eigen::Isometry3d &T);

/// The measured pixels in the same layout.
Eigen::VectorXd measured_pixels(const StationViews &v);

/// Pixel noise per coordinate (px) pooled over the stations' own pose fits
/// (each station's pose refined on its pixels; residual sum of squares over
/// 4n - 6 degrees of freedom each). Independent of the robot's noise.
/// Throws Error when no station has views.
double pooled_pixel_sigma(const RigCameras &rig,
                          const std::vector<Station> &stations);

/// T_model_rig for pose lines in `reference`: identity when it is the
/// model's frame, reference_from_left for "left-camera" (a DLT model),
/// world_from_left^-1 for "world" over a pinhole model with
/// world_from_left. Throws Error naming both frames otherwise (a world map's
/// frame among them: it is placed frame by frame).
Eigen::Isometry3d model_from_rig(const StereoModel &model,
                                 const std::string &reference);

/// Fills each station's views from detection lines (docs/json-lines.md,
/// "Detections", both views; read_detection_lines) by the station's frame:
/// target `target_id`'s vertices in both views, put in the labelling of the
/// station's pose (direct or half turn, whichever reprojects closer), the
/// points from the catalog's geometry. Throws Error naming the station when
/// a view has no such target, or when neither labelling reprojects within
/// max_px (the detections are not those of the pose lines).
void attach_station_views(std::vector<Station> &stations,
                          const std::string &detections_path, int target_id,
                          const Catalog &catalog, const RigCameras &rig,
                          double max_px = 3.0);

} // namespace poscom
