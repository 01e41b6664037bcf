#include "poscom/cell/station_views.h"

#include "poscom/core/error.h"
#include "poscom/stereo/collect.h"
#include "poscom/stereo/pose_fit.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace poscom {

std::optional<Eigen::VectorXd> station_pixels(const RigCameras &rig,
                                              const StationViews &v,
                                              const Eigen::Isometry3d &T) {
  const size_t n = v.points_target.size();
  Eigen::VectorXd px(4 * n);
  const Eigen::Isometry3d T_model_target = rig.T_model_rig * T;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d X = T_model_target * v.points_target[i];
    const auto a = rig.model->project(0, X), b = rig.model->project(1, X);
    if (!a || !b)
      return std::nullopt;
    px.segment<2>(2 * i) = *a;
    px.segment<2>(2 * (n + i)) = *b;
  }
  return px;
}

Eigen::VectorXd measured_pixels(const StationViews &v) {
  const size_t n = v.points_target.size();
  Eigen::VectorXd px(4 * n);
  for (size_t i = 0; i < n; ++i) {
    px.segment<2>(2 * i) = v.px_left[i];
    px.segment<2>(2 * (n + i)) = v.px_right[i];
  }
  return px;
}

double pooled_pixel_sigma(const RigCameras &rig,
                          const std::vector<Station> &stations) {
  double ss = 0, dof = 0;
  for (const auto &s : stations) {
    if (s.views.empty())
      continue;
    // The pose fit works in the model's frame.
    Eigen::Isometry3d T = rig.T_model_rig * s.T_rig_target;
    if (!refine_pose_reprojection(*rig.model, s.views.points_target,
                                  s.views.px_left, s.views.px_right, T))
      continue;
    const RigCameras model_frame{rig.model, Eigen::Isometry3d::Identity()};
    const auto p = station_pixels(model_frame, s.views, T);
    if (!p)
      continue;
    ss += (measured_pixels(s.views) - *p).squaredNorm();
    dof += double(p->size()) - 6;
  }
  if (!(dof > 0))
    throw Error("hand-eye: no station's detections reproject through the "
                "calibration");
  return std::sqrt(ss / dof);
}

Eigen::Isometry3d model_from_rig(const StereoModel &model,
                                 const std::string &reference) {
  if (reference == model.reference_frame())
    return Eigen::Isometry3d::Identity();
  if (reference == "left-camera") // a DLT's world, from its camera 1
    return model.reference_from_left();
  const auto wfl = model.world_from_left();
  if (reference == "world" && wfl)
    return model.reference_from_left() * wfl->inverse();
  throw Error("hand-eye: the pose lines are in '" + reference +
              "' but the calibration projects from '" +
              model.reference_frame() + "'" +
              (reference == "world" ? " and has no world_from_left" : "") +
              ": locate the poses with this calibration and --reference " +
              model.reference_frame());
}

namespace {

std::string read_text(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// RMS distance (px) of the detected vertices of one view from the pose's
// points, in the order `order` (direct or half turn).
double view_fit_px(const RigCameras &rig, const Eigen::Isometry3d &T,
                   const std::vector<Eigen::Vector3d> &points, int view,
                   const TargetDetection &d,
                   const std::array<int, TargetGeometry::kVertexCount> &order) {
  double ss = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const auto p = rig.model->project(view, rig.T_model_rig * T * points[i]);
    if (!p)
      return INFINITY;
    ss += (*p - d.vertices_px[order[i]]).squaredNorm();
  }
  return std::sqrt(ss / double(points.size()));
}

const TargetDetection *find_target(const ViewDetections &v, int id) {
  const TargetDetection *found = nullptr;
  for (const auto &t : v.targets)
    if (t.id == id || (id < 0 && v.targets.size() == 1)) {
      if (found)
        return nullptr; // two instances: which one is the pose's is unknown
      found = &t;
    }
  return found;
}

} // namespace

void attach_station_views(std::vector<Station> &stations,
                          const std::string &detections_path, int target_id,
                          const Catalog &catalog, const RigCameras &rig,
                          double max_px) {
  DetectionSequence seq;
  read_detection_lines(read_text(detections_path), detections_path, -1, seq);
  constexpr std::array<int, 8> kDirect = {0, 1, 2, 3, 4, 5, 6, 7};
  for (auto &s : stations) {
    const std::string where = detections_path + ": " + s.label;
    const auto f = seq.find(s.frame);
    if (s.frame < 0 || f == seq.end())
      throw Error(where + ": no detection lines of frame " +
                  std::to_string(s.frame) +
                  " (the pose lines' frames pair them)");
    const TargetDetection *d[2] = {find_target(f->second[0], target_id),
                                   find_target(f->second[1], target_id)};
    for (int v = 0; v < 2; ++v)
      if (!d[v])
        throw Error(where + ": the " + (v ? "right" : "left") +
                    " view has no single target " +
                    (target_id < 0 ? std::string("(give --target-id)")
                                   : std::to_string(target_id)));
    const CatalogEntry *e = catalog.find(d[0]->id);
    if (!e)
      throw Error(where + ": target " + std::to_string(d[0]->id) +
                  " is not in the catalog");
    const auto model_points = e->geometry.vertices_mm();
    StationViews views;
    views.points_target.assign(model_points.begin(), model_points.end());
    for (int v = 0; v < 2; ++v) {
      const double direct = view_fit_px(rig, s.T_rig_target,
                                        views.points_target, v, *d[v], kDirect);
      const double turned =
          view_fit_px(rig, s.T_rig_target, views.points_target, v, *d[v],
                      TargetGeometry::kHalfTurn);
      if (!(std::min(direct, turned) <= max_px))
        throw Error(where + ": the " + (v ? "right" : "left") +
                    " view's vertices are " +
                    std::to_string(std::min(direct, turned)).substr(0, 6) +
                    " px from the pose line's target: not the same "
                    "detections, not this calibration, or not this "
                    "catalog's geometry");
      const auto &order =
          direct <= turned ? kDirect : TargetGeometry::kHalfTurn;
      auto &px = v ? views.px_right : views.px_left;
      for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
        px.push_back(d[v]->vertices_px[order[i]]);
    }
    s.views = std::move(views);
  }
}

} // namespace poscom
