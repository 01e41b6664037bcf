#include "poscom/stereo/collect.h"

#include "poscom/core/error.h"
#include "poscom/stereo/dlt_calibration.h"

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <sstream>

namespace poscom {

using nlohmann::json;

namespace {

// A finite number (JSON allows 1e999, which parses to inf).
double number(const json &j, const std::string &where) {
  if (!j.is_number())
    throw Error(where + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v))
    throw Error(where + ": not finite");
  return v;
}

Eigen::Vector3d vec3(const json &j, const std::string &where) {
  if (!j.is_array() || j.size() != 3)
    throw Error(where + ": expected [x, y, z]");
  return {number(j[0], where), number(j[1], where), number(j[2], where)};
}

// A frame number: an integer that fits int64 (a larger unsigned one would
// wrap to a negative frame).
int64_t frame_of(const json &j, const std::string &where) {
  if (!j.is_object() || !j.contains("frame") ||
      !j["frame"].is_number_integer() ||
      (j["frame"].is_number_unsigned() &&
       j["frame"].get<uint64_t>() > uint64_t(INT64_MAX)))
    throw Error(where + ": frame: missing or not an integer");
  return j["frame"].get<int64_t>();
}

// A target id in 0..1000000, as the catalog allows.
int id_of(const json &t, const std::string &where) {
  if (!t.is_object() || !t.contains("id") || !t["id"].is_number_integer() ||
      (t["id"].is_number_unsigned() && t["id"].get<uint64_t>() > 1000000) ||
      t["id"].get<int64_t>() < 0 || t["id"].get<int64_t>() > 1000000)
    throw Error(where + ".id: missing or not an integer id");
  return int(t["id"].get<int64_t>());
}

std::vector<json> json_objects(const std::string &text,
                               const std::string &source) {
  std::vector<json> out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    try { // a whole document (e.g. truth.json)?
      json doc = json::parse(text);
      if (doc.contains("frames") && doc["frames"].is_array()) {
        for (auto &f : doc["frames"])
          out.push_back(f);
        return out;
      }
      out.push_back(doc);
      return out;
    } catch (const json::exception &) {
      // fall through: JSON lines
    }
  }
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    try {
      out.push_back(json::parse(line));
    } catch (const json::exception &e) {
      throw Error(source + ": line " + std::to_string(n) +
                  ": not valid JSON (" + e.what() + ")");
    }
  }
  return out;
}

Eigen::Isometry3d pose_of(const json &t, const std::string &where) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (t.contains("T_world_target")) {
    const json &m = t["T_world_target"];
    if (!m.is_array() || m.size() != 4)
      throw Error(where + ".T_world_target: expected 4x4");
    for (int r = 0; r < 3; ++r) {
      if (!m[r].is_array() || m[r].size() != 4)
        throw Error(where + ".T_world_target: expected 4x4");
      for (int c = 0; c < 4; ++c)
        T.matrix()(r, c) = number(m[r][c], where + ".T_world_target");
    }
    return T;
  }
  if (!t.contains("position_mm") || !t.contains("rotation") ||
      !t["rotation"].is_array() || t["rotation"].size() != 9)
    throw Error(where + ": needs vertices_mm, T_world_target or "
                        "position_mm + rotation");
  T.translation() = vec3(t["position_mm"], where + ".position_mm");
  for (int i = 0; i < 9; ++i)
    T.linear()(i / 3, i % 3) = number(t["rotation"][i], where + ".rotation");
  return T;
}

MeasuredSequence measured_json(const std::string &text,
                               const std::string &source,
                               const Catalog &catalog) {
  MeasuredSequence out;
  for (const json &f : json_objects(text, source)) {
    const int64_t frame = frame_of(f, source);
    if (!f.contains("targets") || !f["targets"].is_array())
      throw Error(source + ": frame " + std::to_string(frame) +
                  ": targets: missing or not an array");
    for (const json &t : f["targets"]) {
      const int id =
          id_of(t, source + ": frame " + std::to_string(frame) + ": target");
      const std::string where = source + ": frame " + std::to_string(frame) +
                                ": id " + std::to_string(id);
      auto &v = out[frame][id];
      const char *key = t.contains("vertices_world_mm") ? "vertices_world_mm"
                        : t.contains("vertices_mm")     ? "vertices_mm"
                                                        : nullptr;
      if (key) {
        if (!t[key].is_array() || t[key].size() != 8)
          throw Error(where + "." + key + ": expected 8 points");
        for (int i = 0; i < 8; ++i)
          v[i] = vec3(t[key][i], where + "." + key);
        continue;
      }
      const Eigen::Isometry3d T = pose_of(t, where);
      const CatalogEntry *e = catalog.find(id);
      const auto model = (e ? e->geometry : TargetGeometry{}).vertices_mm();
      for (int i = 0; i < 8; ++i)
        v[i] = T * model[i];
    }
  }
  return out;
}

MeasuredSequence measured_csv(const std::string &text,
                              const std::string &source) {
  MeasuredSequence out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#')
      continue;
    if (!header) {
      if (line.rfind("frame,id,vertex,x,y,z", 0) != 0)
        throw Error(source + ": line " + std::to_string(n) +
                    ": header: expected frame,id,vertex,x,y,z");
      header = true;
      continue;
    }
    double v[6];
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1],
                    &v[2], &v[3], &v[4], &v[5]) != 6 ||
        !std::isfinite(v[3] + v[4] + v[5]) || !(v[2] >= 0 && v[2] <= 7) ||
        // frame and id as integers; out of range they cannot be cast
        !(std::abs(v[0]) < 9e18) || v[0] != std::floor(v[0]) ||
        !(v[1] >= 0 && v[1] <= 1000000) || v[1] != std::floor(v[1]) ||
        v[2] != std::floor(v[2]))
      throw Error(source + ": line " + std::to_string(n) +
                  ": expected frame,id (0..1000000),vertex (0..7) integers "
                  "and x,y,z numbers");
    out[int64_t(v[0])][int(v[1])][int(v[2])] =
        Eigen::Vector3d(v[3], v[4], v[5]);
  }
  return out;
}

} // namespace

namespace {

// A pixel [x, y]: two finite numbers within +-1e7 px (beyond that the
// file is corrupt; squared distances would overflow).
Eigen::Vector2d pixel(const json &p, const std::string &where) {
  if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
    throw Error(where + ": expected [x, y]");
  const Eigen::Vector2d v(p[0].get<double>(), p[1].get<double>());
  if (!v.allFinite())
    throw Error(where + ": not finite");
  if (v.cwiseAbs().maxCoeff() > 1e7)
    throw Error(where + ": out of range (|px| > 1e7)");
  return v;
}

TargetDetection detection_of(const json &t, const std::string &where) {
  TargetDetection td;
  if (!t.is_object())
    throw Error(where + ": not an object");
  td.id = id_of(t, where);
  const json &vp = t.contains("vertices_px") ? t["vertices_px"] : json();
  if (!vp.is_array() || vp.size() != 8)
    throw Error(where + ".vertices_px: expected 8 points");
  for (int i = 0; i < 8; ++i)
    td.vertices_px[i] =
        pixel(vp[i], where + ".vertices_px[" + std::to_string(i) + "]");
  if (t.contains("center_px"))
    td.center_px = pixel(t["center_px"], where + ".center_px");
  return td;
}

} // namespace

void read_detection_lines(const std::string &text, const std::string &source,
                          int view, DetectionSequence &seq) {
  int n = 0;
  for (const json &j : json_objects(text, source)) {
    const std::string where = source + ": object " + std::to_string(++n);
    if (!j.is_object())
      throw Error(where + ": not an object");
    int v = view;
    if (v < 0) {
      const json name = j.contains("view") ? j["view"] : json();
      if (name != "left" && name != "right")
        throw Error(where + ": view: expected \"left\" or \"right\"");
      v = name == "left" ? 0 : 1;
    }
    const int64_t frame = frame_of(j, where);
    if (!j.contains("targets") || !j["targets"].is_array())
      throw Error(where + ": targets: missing or not an array");
    ViewDetections &d = seq[frame][v];
    int k = 0;
    for (const json &t : j["targets"])
      d.targets.push_back(
          detection_of(t, where + ": targets[" + std::to_string(k++) + "]"));
  }
}

MeasuredSequence read_measured_positions(const std::string &text,
                                         const std::string &source,
                                         const Catalog &catalog) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
    throw Error(source + ": empty");
  if (text[first] == '{')
    return measured_json(text, source, catalog);
  return measured_csv(text, source);
}

namespace {

struct Group {
  int64_t frame;
  int id;
  std::vector<int> vertices;
  std::vector<Eigen::Vector3d> world;
  const TargetDetection *det[2];
  bool half[2] = {false, false};
};

Eigen::Vector2d pixel(const Group &g, int v, size_t k) {
  const int i = g.vertices[k];
  return g.det[v]->vertices_px[g.half[v] ? TargetGeometry::kHalfTurn[i] : i];
}

// Linear DLT on all groups of view v; flip groups that fit better turned.
void resolve_half_turns(std::vector<Group> &groups, int v) {
  for (int round = 0; round < 6; ++round) {
    Eigen::Vector3d lo = groups[0].world[0], hi = lo;
    for (const auto &g : groups)
      for (const auto &X : g.world) {
        lo = lo.cwiseMin(X);
        hi = hi.cwiseMax(X);
      }
    const Eigen::Vector3d off = 0.5 * (lo + hi);
    const Eigen::Vector3d sc = (0.5 * (hi - lo)).cwiseMax(1e-3);
    std::vector<Eigen::Vector3d> Xn;
    std::vector<Eigen::Vector2d> fn;
    for (const auto &g : groups)
      for (size_t k = 0; k < g.world.size(); ++k) {
        Xn.push_back((g.world[k] - off).cwiseQuotient(sc));
        fn.push_back(pixel(g, v, k) / 1000.0);
      }
    if (Xn.size() < 12)
      return;
    DltCamera cam;
    cam.a = solve_linear_dlt(Xn, fn);
    bool changed = false;
    for (auto &g : groups) {
      const bool before = g.half[v];
      double e[2] = {0, 0};
      for (int h = 0; h < 2; ++h) {
        g.half[v] = h;
        for (size_t k = 0; k < g.world.size(); ++k) {
          const auto p = cam.dlt((g.world[k] - off).cwiseQuotient(sc));
          e[h] += p ? (*p * 1000.0 - pixel(g, v, k)).squaredNorm() : 1e30;
        }
      }
      g.half[v] = e[1] < e[0];
      changed = changed || g.half[v] != before;
    }
    if (!changed)
      return;
  }
}

} // namespace

std::vector<Correspondence>
collect_correspondences(const DetectionSequence &det,
                        const MeasuredSequence &measured,
                        const CollectOptions &opts, CollectStats *stats) {
  if (opts.vertices != 4 && opts.vertices != 8)
    throw Error("collect: vertices: must be 4 or 8");
  CollectStats st;
  std::vector<int> which = opts.vertices == 4
                               ? std::vector<int>{0, 5, 6, 3}
                               : std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7};
  std::vector<Group> groups;
  for (const auto &[frame, views] : det) {
    ++st.frames;
    const auto m = measured.find(frame);
    std::map<int, std::array<std::vector<const TargetDetection *>, 2>> by_id;
    for (int v = 0; v < 2; ++v)
      for (const auto &t : views[v].targets)
        by_id[t.id][v].push_back(&t);
    for (const auto &[id, tv] : by_id) {
      if (tv[0].empty() || tv[1].empty()) {
        ++st.skipped_missing_view;
        continue;
      }
      if (tv[0].size() > 1 || tv[1].size() > 1) {
        ++st.skipped_duplicate_id; // which instance was measured is unknown
        continue;
      }
      if (m == measured.end() || !m->second.count(id)) {
        ++st.skipped_not_measured;
        continue;
      }
      const auto &mv = m->second.at(id);
      Group g{frame, id, which, {}, {tv[0][0], tv[1][0]}};
      bool complete = true;
      for (int i : which) {
        complete = complete && mv[i].has_value();
        if (mv[i])
          g.world.push_back(*mv[i]);
      }
      if (!complete) {
        ++st.skipped_missing_vertex;
        continue;
      }
      groups.push_back(g);
    }
  }
  if (opts.resolve_half_turn && !groups.empty())
    for (int v = 0; v < 2; ++v)
      resolve_half_turns(groups, v);
  std::vector<Correspondence> out;
  for (const auto &g : groups) {
    ++st.targets_used;
    for (int v = 0; v < 2; ++v)
      st.half_turns[v] += g.half[v];
    for (size_t k = 0; k < g.world.size(); ++k) {
      Correspondence c;
      c.world_mm = g.world[k];
      c.px[0] = pixel(g, 0, k);
      c.px[1] = pixel(g, 1, k);
      c.frame = int(g.frame);
      c.id = g.id;
      c.vertex = g.vertices[k];
      out.push_back(c);
    }
  }
  if (stats)
    *stats = st;
  return out;
}

} // namespace poscom
