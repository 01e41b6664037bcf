#include "poscom/core/json_lines.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <nlohmann/json.hpp>

namespace poscom {

// Ordered: the header fields come first, in the documented order.
using json = nlohmann::ordered_json;

namespace {

json source_field(const std::vector<std::string> &source) {
  if (source.empty())
    return nullptr;
  if (source.size() == 1)
    return source[0];
  return json{{"left", source[0]}, {"right", source[1]}};
}

json header(const LineStamp &s) {
  json j;
  j["schema_version"] = kJsonLinesSchemaVersion;
  j["frame"] = s.frame;
  j["pts_ns"] = s.pts_ns >= 0 ? json(s.pts_ns) : json(nullptr);
  j["capture_utc"] =
      s.capture_utc_ns >= 0 ? json(utc_iso8601_ms(s.capture_utc_ns)) : json();
  j["source"] = source_field(s.source);
  return j;
}

// Rounded so that lines stay short yet keep well below the accuracy we claim.
double r6(double v) { return std::round(v * 1e6) / 1e6; }
double r4(double v) { return std::round(v * 1e4) / 1e4; }
// Covariances span many decades (1e-10 rad^2 .. 1 mm^2): significant digits.
double sig4(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.4g", v);
  return std::strtod(s, nullptr);
}

void add_covariance(json &o, const Eigen::Matrix<double, 6, 6> &C) {
  json cov = json::array(), pos = json::array(), rot = json::array();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c)
      cov.push_back(sig4(C(r, c)));
  for (int k = 0; k < 3; ++k) {
    pos.push_back(sig4(std::sqrt(std::max(0.0, C(k, k)))));
    rot.push_back(sig4(std::sqrt(std::max(0.0, C(k + 3, k + 3))) * 180 / M_PI));
  }
  o["position_sigma_mm"] = pos;
  o["rotation_sigma_deg"] = rot;
  o["covariance"] = cov;
}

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

std::string utc_iso8601_ms(int64_t utc_ns) {
  const int64_t ms = utc_ns / 1000000;
  const std::time_t seconds = std::time_t(ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[80]; // room for any int fields gcc can imagine (-Wformat-truncation)
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ",
                tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour,
                tm.tm_min, tm.tm_sec, int(ms % 1000));
  return buf;
}

std::string detections_json_line(int64_t frame, int64_t pts_ns,
                                 const std::string &view,
                                 const ViewDetections &dets) {
  LineStamp s;
  s.frame = frame;
  s.pts_ns = pts_ns;
  return detections_json_line(s, view, dets);
}

std::string poses_json_line(int64_t frame, int64_t pts_ns,
                            const FramePoses &poses) {
  LineStamp s;
  s.frame = frame;
  s.pts_ns = pts_ns;
  return poses_json_line(s, poses);
}

// Targets without an id (unidentified, saturated): what was measured.
static json unnamed_targets(const std::vector<TargetDetection> &ts) {
  json out = json::array();
  for (const auto &t : ts) {
    json verts = json::array();
    for (const auto &v : t.vertices_px)
      verts.push_back(point(v));
    out.push_back({{"ratio", r4(t.ratio)},
                   {"vertices_px", verts},
                   {"center_px", point(t.center_px)},
                   {"score", r4(t.score)}});
  }
  return out;
}

std::string detections_json_line(const LineStamp &stamp,
                                 const std::string &view,
                                 const ViewDetections &dets) {
  json j = header(stamp);
  j["view"] = view;
  json targets = json::array();
  for (const auto &t : dets.targets) {
    json verts = json::array();
    for (const auto &v : t.vertices_px)
      verts.push_back(point(v));
    json o = {{"id", t.id},
              {"ratio", r4(t.ratio)},
              {"vertices_px", verts},
              {"center_px", point(t.center_px)},
              {"score", r4(t.score)}};
    // Marked targets only: lines of plain targets keep their layout.
    if (t.mark != MarkState::kNone)
      o["mark"] = to_string(t.mark);
    targets.push_back(o);
  }
  j["targets"] = targets;
  // Only when there are any: lines of named targets keep their layout.
  if (!dets.unidentified.empty())
    j["unidentified"] = unnamed_targets(dets.unidentified);
  if (!dets.saturated.empty())
    j["saturated"] = unnamed_targets(dets.saturated);
  return j.dump();
}

std::string rig_name_problem(const std::string &rig) {
  if (rig.empty() || rig.size() > 64)
    return "rig name '" + rig + "' must have 1 to 64 characters";
  for (const char c : rig)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' &&
        c != '.')
      return "rig name '" + rig +
             "' may hold letters, digits, '-', '_' and '.' only";
  return "";
}

json poses_json(const LineStamp &stamp, const FramePoses &poses) {
  json j = header(stamp);
  j["rig"] = poses.rig.empty() ? json(nullptr) : json(poses.rig);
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
    const Eigen::Quaterniond q = t.quaternion();
    o["quaternion_wxyz"] =
        json::array({r6(q.w()), r6(q.x()), r6(q.y()), r6(q.z())});
    if (t.covariance)
      add_covariance(o, *t.covariance);
    targets.push_back(o);
  }
  j["targets"] = targets;
  if (poses.T_world_left)
    j["world_from_left"] = isometry(*poses.T_world_left);
  return j;
}

std::string poses_json_line(const LineStamp &stamp, const FramePoses &poses) {
  return poses_json(stamp, poses).dump();
}

} // namespace poscom
