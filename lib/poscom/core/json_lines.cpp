#include "poscom/core/json_lines.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace poscom {

using nlohmann::json;

namespace {

json header(int64_t frame, int64_t pts_ns) {
  json j;
  j["frame"] = frame;
  j["pts_ns"] = pts_ns >= 0 ? json(pts_ns) : json(nullptr);
  return j;
}

// Rounded so that lines stay short yet keep well below the accuracy we claim.
double r6(double v) { return std::round(v * 1e6) / 1e6; }
double r4(double v) { return std::round(v * 1e4) / 1e4; }

json point(const Eigen::Vector2d &p) {
  return json::array({r4(p.x()), r4(p.y())});
}
json point(const Eigen::Vector3d &p) {
  return json::array({r4(p.x()), r4(p.y()), r4(p.z())});
}

json isometry(const Eigen::Isometry3d &T) {
  json rot = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      rot.push_back(r6(T.linear()(r, c)));
  return {{"position_mm", point(Eigen::Vector3d(T.translation()))},
          {"rotation", rot}};
}

} // namespace

std::string detections_json_line(int64_t frame, int64_t pts_ns,
                                 const std::string &view,
                                 const ViewDetections &dets) {
  json j = header(frame, pts_ns);
  j["view"] = view;
  json targets = json::array();
  for (const auto &t : dets.targets) {
    json verts = json::array();
    for (const auto &v : t.vertices_px)
      verts.push_back(point(v));
    targets.push_back({{"id", t.id},
                       {"ratio", r4(t.ratio)},
                       {"vertices_px", verts},
                       {"center_px", point(t.center_px)},
                       {"score", r4(t.score)}});
  }
  j["targets"] = targets;
  return j.dump();
}

std::string poses_json_line(int64_t frame, int64_t pts_ns,
                            const FramePoses &poses) {
  json j = header(frame, pts_ns);
  j["reference"] = poses.reference;
  json targets = json::array();
  for (const auto &t : poses.targets) {
    json o = isometry(t.T_ref_target);
    o["id"] = t.id;
    json verts = json::array();
    for (const auto &v : t.vertices_mm)
      verts.push_back(point(v));
    o["vertices_mm"] = verts;
    o["angle_deg"] = r4(t.angle_deg);
    o["rms_mm"] = r4(t.rms_mm);
    o["reprojection_px"] = r4(t.reprojection_px);
    o["symmetry"] = t.symmetry;
    targets.push_back(o);
  }
  j["targets"] = targets;
  if (poses.T_world_left)
    j["world_from_left"] = isometry(*poses.T_world_left);
  return j.dump();
}

} // namespace poscom
