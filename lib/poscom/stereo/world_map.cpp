#include "poscom/stereo/world_map.h"

#include "poscom/core/error.h"
#include "poscom/stereo/pose_fit.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace poscom {

using nlohmann::json;

const MappedTarget *WorldMap::find(int id) const {
  for (const auto &t : targets)
    if (t.id == id)
      return &t;
  return nullptr;
}

namespace {

std::vector<double> numbers(const json &j, size_t n, const std::string &where) {
  if (!j.is_array() || j.size() != n)
    throw Error(where + ": expected an array of " + std::to_string(n) +
                " numbers");
  std::vector<double> v;
  for (const auto &x : j) {
    if (!x.is_number() || !std::isfinite(x.get<double>()))
      throw Error(where + ": not a finite number");
    // 1e9 mm = 1000 km: beyond that the file is corrupt, and the rig fit's
    // squared distances would lose all precision.
    if (std::abs(x.get<double>()) > 1e9)
      throw Error(where + ": out of range (|value| > 1e9)");
    v.push_back(x.get<double>());
  }
  return v;
}

MappedTarget parse_target(const json &t, const std::string &where,
                          const TargetGeometry &geometry) {
  MappedTarget m;
  if (!t.is_object() || !t.contains("id") || !t["id"].is_number_integer())
    throw Error(where + ".id: missing or not an integer");
  m.id = t["id"].get<int>();
  const auto model = geometry.vertices_mm();
  if (t.contains("vertices_mm")) {
    const json &v = t["vertices_mm"];
    if (!v.is_array() || v.size() != 8)
      throw Error(where + ".vertices_mm: expected 8 points");
    std::vector<Eigen::Vector3d> meas, mod(model.begin(), model.end());
    for (int i = 0; i < 8; ++i) {
      const auto p =
          numbers(v[i], 3, where + ".vertices_mm[" + std::to_string(i) + "]");
      m.vertices_mm[i] = {p[0], p[1], p[2]};
      meas.push_back(m.vertices_mm[i]);
    }
    const auto T = fit_rigid(mod, meas);
    if (!T)
      throw Error(where + ".vertices_mm: degenerate (collinear) vertices");
    m.T_world_target = *T;
    m.vertices_measured = true;
    return m;
  }
  if (!t.contains("position_mm") || !t.contains("rotation"))
    throw Error(where + ": needs vertices_mm or position_mm + rotation");
  const auto p = numbers(t["position_mm"], 3, where + ".position_mm");
  const auto r = numbers(t["rotation"], 9, where + ".rotation");
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i)
    R(i / 3, i % 3) = r[i];
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-5 ||
      R.determinant() < 0)
    throw Error(where + ".rotation: not a rotation matrix");
  m.T_world_target.linear() = R;
  m.T_world_target.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  for (int i = 0; i < 8; ++i)
    m.vertices_mm[i] = m.T_world_target * model[i];
  return m;
}

} // namespace

WorldMap parse_world_map_json(const std::string &text,
                              const std::string &source,
                              const TargetGeometry &geometry) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception &e) {
    throw Error(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("poscom_world_map"))
    throw Error(source + ": poscom_world_map: missing");
  if (j["poscom_world_map"] != 1)
    throw Error(source + ": poscom_world_map: unsupported version");
  WorldMap map;
  if (j.contains("frame")) {
    if (!j["frame"].is_string() || j["frame"].get<std::string>().empty())
      throw Error(source + ": frame: not a non-empty string");
    map.frame = j["frame"].get<std::string>();
  }
  if (!j.contains("targets") || !j["targets"].is_array())
    throw Error(source + ": targets: missing or not an array");
  for (size_t i = 0; i < j["targets"].size(); ++i) {
    const std::string where = source + ": targets[" + std::to_string(i) + "]";
    MappedTarget m = parse_target(j["targets"][i], where, geometry);
    if (map.find(m.id))
      throw Error(where + ".id: duplicate id " + std::to_string(m.id));
    map.targets.push_back(m);
  }
  return map;
}

WorldMap load_world_map(const std::string &path,
                        const TargetGeometry &geometry) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot read file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_world_map_json(s.str(), path, geometry);
}

std::string world_map_to_json(const WorldMap &map) {
  json targets = json::array();
  for (const auto &t : map.targets) {
    json rot = json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        rot.push_back(t.T_world_target.linear()(r, c));
    const Eigen::Vector3d p = t.T_world_target.translation();
    targets.push_back({{"id", t.id},
                       {"position_mm", {p.x(), p.y(), p.z()}},
                       {"rotation", rot}});
  }
  return json{
      {"poscom_world_map", 1}, {"frame", map.frame}, {"targets", targets}}
      .dump(2);
}

} // namespace poscom
