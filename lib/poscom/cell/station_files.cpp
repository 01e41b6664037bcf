#include "poscom/cell/station_files.h"

#include "poscom/core/error.h"
#include "poscom/core/pose_line_reader.h"

#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

namespace poscom {

using nlohmann::json;

namespace {

std::vector<std::string> split_csv(const std::string &line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}

double csv_number(const std::string &s, const std::string &where) {
  char *end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    throw Error(where + ": '" + s + "' is not a number");
  // 1e7 mm = 10 km: beyond any robot cell; the file is corrupt.
  if (std::abs(v) > 1e7)
    throw Error(where + ": " + s + " is out of range");
  return v;
}

Eigen::Isometry3d pose_of(const json &t, const std::string &where) {
  const json &p = t.at("position_mm");
  const json &r = t.at("rotation");
  if (!p.is_array() || p.size() != 3 || !r.is_array() || r.size() != 9)
    throw Error(where + ": position_mm needs 3 and rotation 9 numbers");
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i)
    R(i / 3, i % 3) = r[i].get<double>();
  // Lines carry 6 decimals: re-orthonormalise, but refuse a non-rotation.
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 ||
      R.determinant() < 0)
    throw Error(where + ".rotation: not a rotation matrix");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation(R);
  T.translation() = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(),
                                    p[2].get<double>());
  if (!T.matrix().allFinite())
    throw Error(where + ": not finite");
  return T;
}

// The covariance of target `id` as the pose-line reader checks it (36
// finite numbers, positive semi-definite).
Eigen::Matrix<double, 6, 6> covariance_of(const std::string &line, int id,
                                          const std::string &where) {
  const PoseLine pl = parse_pose_line(line, where);
  for (const auto &t : pl.poses.targets)
    if (t.id == id && t.covariance)
      return *t.covariance;
  throw Error(where + ": target " + std::to_string(id) +
              ": covariance unreadable");
}

Station station(const std::string &label, const RobotRow &r,
                const TargetObservation &o) {
  Station s;
  s.label = label;
  s.T_base_flange = r.T_base_flange;
  s.T_rig_target = o.T_rig_target;
  s.rig_covariance = o.covariance;
  s.frame = o.frame;
  return s;
}

} // namespace

std::vector<RobotRow> load_robot_csv(const std::string &path,
                                     RotationFormat format) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line))
    throw Error(path + ": empty file");
  const auto header = split_csv(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i)
    col[header[i]] = i;
  const bool by_time = col.count("time_s") && !col.count("frame");
  std::vector<std::string> need = {by_time ? "time_s" : "frame", "x_mm", "y_mm",
                                   "z_mm"};
  for (const auto &c : rotation_columns(format))
    need.push_back(c);
  for (const auto &c : need)
    if (!col.count(c))
      throw Error(path + ": header has no column '" + c +
                  "' (see --rotation; expected " +
                  [&] {
                    std::string s;
                    for (const auto &n : need)
                      s += (s.empty() ? "" : ",") + n;
                    return s;
                  }() +
                  ")");
  std::vector<RobotRow> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    const auto cells = split_csv(line);
    auto value = [&](const std::string &c) {
      const std::string where = path + ":" + std::to_string(n) + ": " + c;
      if (col[c] >= cells.size())
        throw Error(where + ": missing");
      return csv_number(cells[col[c]], where);
    };
    RobotRow r;
    r.line = n;
    if (by_time)
      r.time_s = value("time_s");
    else
      r.frame = long(value("frame"));
    for (int k = 0; k < 3; ++k)
      r.T_base_flange.translation()[k] =
          value(std::string(1, "xyz"[k]) + "_mm");
    std::vector<double> rv;
    for (const auto &c : rotation_columns(format))
      rv.push_back(value(c));
    try {
      r.T_base_flange.linear() = rotation_from_values(format, rv);
    } catch (const Error &e) {
      throw Error(path + ":" + std::to_string(n) + ": " + e.what());
    }
    rows.push_back(r);
  }
  if (rows.empty())
    throw Error(path + ": no rows after the header");
  return rows;
}

std::vector<TargetObservation> load_target_poses(const std::string &path,
                                                 int target_id, int *skipped) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open");
  std::vector<TargetObservation> out;
  int n = 0, skip = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    const std::string where = path + ":" + std::to_string(n);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception &e) {
      throw Error(where + ": not JSON (" + e.what() + ")");
    }
    try {
      if (!j.is_object() || !j.contains("targets") || !j["targets"].is_array())
        throw Error(where + ": not a pose line (no \"targets\" array)");
      const json &ts = j["targets"];
      const json *found = nullptr;
      if (target_id < 0) {
        if (ts.size() > 1)
          throw Error(where + ": " + std::to_string(ts.size()) +
                      " targets in the line: choose one with --target-id");
        if (ts.size() == 1)
          found = &ts[0];
      } else {
        for (const auto &t : ts)
          if (t.value("id", -1) == target_id) {
            if (found)
              throw Error(where + ": target " + std::to_string(target_id) +
                          " twice in the line: which one is on the flange "
                          "is unknown");
            found = &t;
          }
      }
      if (!found) {
        ++skip;
        continue;
      }
      TargetObservation o;
      o.line = n;
      if (j.contains("frame") && j["frame"].is_number_integer())
        o.frame = j["frame"].get<long>();
      if (j.contains("pts_ns") && j["pts_ns"].is_number_integer())
        o.pts_ns = j["pts_ns"].get<int64_t>();
      if (j.contains("capture_utc") && j["capture_utc"].is_string()) {
        const int64_t ns =
            parse_utc_iso8601_ns(j["capture_utc"].get<std::string>());
        o.capture_s = ns < 0 ? NAN : double(ns) * 1e-9;
      }
      o.reference = j.value("reference", std::string("left-camera"));
      o.T_rig_target = pose_of(*found, where);
      if (found->contains("covariance"))
        o.covariance = covariance_of(line, found->value("id", -1), where);
      out.push_back(o);
    } catch (const json::exception &e) {
      throw Error(where + ": " + e.what());
    }
  }
  if (skipped)
    *skipped = skip;
  return out;
}

namespace {

std::vector<Station> pair_by_time(const std::vector<RobotRow> &robot,
                                  const std::vector<TargetObservation> &obs,
                                  double tolerance_s) {
  std::vector<Station> st;
  for (const auto &r : robot) {
    const TargetObservation *best = nullptr;
    double best_dt = tolerance_s;
    for (const auto &o : obs) {
      const double t = o.pts_ns >= 0 ? o.pts_ns * 1e-9 : o.capture_s;
      if (std::isfinite(t) && std::abs(t - r.time_s) <= best_dt) {
        best_dt = std::abs(t - r.time_s);
        best = &o;
      }
    }
    if (!best)
      throw Error("robot line " + std::to_string(r.line) + " (time_s " +
                  std::to_string(r.time_s) +
                  "): no pose line within the time tolerance of " +
                  std::to_string(tolerance_s) + " s (pts_ns or capture_utc)");
    char label[48];
    std::snprintf(label, sizeof label, "t=%.3f s", r.time_s);
    st.push_back(station(label, r, *best));
  }
  return st;
}

} // namespace

std::vector<Station> pair_stations(const std::vector<RobotRow> &robot,
                                   const std::vector<TargetObservation> &obs,
                                   double tolerance_s) {
  if (!robot.empty() && std::isfinite(robot[0].time_s))
    return pair_by_time(robot, obs, tolerance_s);
  std::map<long, const TargetObservation *> by_frame;
  bool distinct = true;
  for (const auto &o : obs)
    distinct = by_frame.emplace(o.frame, &o).second && distinct;
  bool all_found = distinct;
  for (const auto &r : robot)
    all_found = all_found && by_frame.count(r.frame);
  std::vector<Station> st;
  if (all_found) {
    for (const auto &r : robot)
      st.push_back(
          station("frame " + std::to_string(r.frame), r, *by_frame[r.frame]));
    return st;
  }
  if (robot.size() != obs.size())
    throw Error(std::to_string(robot.size()) + " robot rows but " +
                std::to_string(obs.size()) +
                " pose lines with the target, and the frames do not pair "
                "(give each pose line the robot row's frame)");
  for (size_t i = 0; i < robot.size(); ++i)
    st.push_back(
        station("frame " + std::to_string(robot[i].frame), robot[i], obs[i]));
  return st;
}

} // namespace poscom
