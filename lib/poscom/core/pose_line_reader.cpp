#include "poscom/core/pose_line_reader.h"

#include "poscom/core/error.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

namespace poscom {

using nlohmann::json;

namespace {

// 1e7 mm = 10 km: beyond any cell; a line with more is corrupt.
constexpr double kMaxAbs = 1e7;
// Entries are written to 6 decimals: a rotation read back is orthonormal to
// about 1e-6; 1e-3 is a matrix that never was a rotation.
constexpr double kRotationTolerance = 1e-3;
constexpr double kIndefiniteTolerance = 1e-2;

double number(const json &v, const std::string &where) {
  if (!v.is_number())
    throw Error(where + ": not a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || std::abs(x) > kMaxAbs)
    throw Error(where + ": " + v.dump() + " is out of range");
  return x;
}

template <int N>
Eigen::Matrix<double, N, 1> vector_of(const json &v, const std::string &where) {
  if (!v.is_array() || v.size() != N)
    throw Error(where + ": expected " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k)
    out[k] = number(v[k], where);
  return out;
}

Eigen::Matrix3d rotation_of(const json &v, const std::string &where) {
  const Eigen::Matrix<double, 9, 1> e = vector_of<9>(v, where);
  Eigen::Matrix3d R;
  R << e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8];
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
          kRotationTolerance ||
      R.determinant() < 0)
    throw Error(where + ": not a rotation matrix");
  // Back to exactly orthonormal, so that products of many stay rotations.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU |
                                               Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Eigen::Isometry3d isometry_of(const json &o, const std::string &where) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = vector_of<3>(o.at("position_mm"), where + ".position_mm");
  T.linear() = rotation_of(o.at("rotation"), where + ".rotation");
  return T;
}

int64_t integer_or_null(const json &j, const char *key,
                        const std::string &where) {
  if (!j.contains(key) || j[key].is_null())
    return -1;
  if (!j[key].is_number_integer())
    throw Error(where + "." + key + ": not an integer");
  return j[key].get<int64_t>();
}

std::string string_or_empty(const json &j, const char *key,
                            const std::string &where) {
  if (!j.contains(key) || j[key].is_null())
    return "";
  if (!j[key].is_string())
    throw Error(where + "." + key + ": not a string");
  return j[key].get<std::string>();
}

TargetPose target_of(const json &t, const std::string &where) {
  if (!t.is_object())
    throw Error(where + ": not an object");
  TargetPose p;
  if (!t.contains("id") || !t["id"].is_number_integer() ||
      t["id"].get<int64_t>() < 0 || t["id"].get<int64_t>() > INT32_MAX)
    throw Error(where + ".id: missing or not a target id");
  p.id = t["id"].get<int>();
  p.T_ref_target = isometry_of(t, where);
  if (t.contains("vertices_mm")) {
    const json &vs = t["vertices_mm"];
    if (!vs.is_array() || vs.size() != p.vertices_mm.size())
      throw Error(where + ".vertices_mm: expected 8 points");
    for (size_t k = 0; k < p.vertices_mm.size(); ++k)
      p.vertices_mm[k] = vector_of<3>(vs[k], where + ".vertices_mm");
  }
  if (t.contains("angle_deg"))
    p.angle_deg = number(t["angle_deg"], where + ".angle_deg");
  if (t.contains("rms_mm"))
    p.rms_mm = number(t["rms_mm"], where + ".rms_mm");
  if (t.contains("reprojection_px"))
    p.reprojection_px =
        number(t["reprojection_px"], where + ".reprojection_px");
  p.symmetry = string_or_empty(t, "symmetry", where);
  if (t.contains("covariance")) {
    const auto c = vector_of<36>(t["covariance"], where + ".covariance");
    Eigen::Matrix<double, 6, 6> C;
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 6; ++k)
        C(r, k) = c[6 * r + k];
    for (int k = 0; k < 6; ++k)
      if (!(C(k, k) >= 0))
        throw Error(where + ".covariance: negative variance");
    C = 0.5 * (C + C.transpose());
    // Written to 4 significant digits, a covariance comes back indefinite
    // by about 1e-4 of its scale at most; 1e-2 is a matrix that never was
    // one (a consumer inverting it would get nonsense).
    const double scale = C.diagonal().maxCoeff();
    const Eigen::Matrix<double, 6, 6> loose =
        C +
        kIndefiniteTolerance * scale * Eigen::Matrix<double, 6, 6>::Identity();
    if (scale > 0 && !loose.ldlt().isPositive())
      throw Error(where + ".covariance: not a covariance (not positive "
                          "semi-definite)");
    p.covariance = C;
  }
  return p;
}

} // namespace

int64_t parse_utc_iso8601_ns(const std::string &text) {
  std::tm tm{};
  int sec = 0, used = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &tm.tm_year,
                  &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &sec,
                  &used) != 6)
    return -1;
  int64_t frac_ns = 0;
  size_t k = size_t(used);
  if (k < text.size() && text[k] == '.') {
    int64_t scale = 100000000;
    for (++k; k < text.size() && std::isdigit(uint8_t(text[k])); ++k) {
      frac_ns += (text[k] - '0') * scale;
      scale /= 10;
    }
  }
  if (k + 1 != text.size() || text[k] != 'Z' || tm.tm_mon < 1 ||
      tm.tm_mon > 12 || tm.tm_mday < 1 || tm.tm_mday > 31 || tm.tm_hour > 23 ||
      tm.tm_min > 59 || sec > 60)
    return -1;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  tm.tm_sec = sec;
  const time_t s = timegm(&tm);
  // ns since 1970 fit int64 until 2262.
  if (s < 0 || s > (INT64_MAX - 999999999) / 1000000000)
    return -1;
  return int64_t(s) * 1000000000 + frac_ns;
}

PoseLine parse_pose_line(const std::string &line, const std::string &where) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception &e) {
    throw Error(where + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object())
    throw Error(where + ": not a JSON object");
  if (j.contains("view"))
    throw Error(where + ": a detection line, not a pose line");
  if (!j.contains("targets") || !j["targets"].is_array())
    throw Error(where + ": no \"targets\" array (not a pose line)");
  PoseLine out;
  try {
    out.stamp.frame = std::max<int64_t>(0, integer_or_null(j, "frame", where));
    out.stamp.pts_ns = integer_or_null(j, "pts_ns", where);
    const std::string utc = string_or_empty(j, "capture_utc", where);
    if (!utc.empty()) {
      out.stamp.capture_utc_ns = parse_utc_iso8601_ns(utc);
      if (out.stamp.capture_utc_ns < 0)
        throw Error(where + ".capture_utc: '" + utc +
                    "' is not an ISO-8601 UTC time");
    }
    out.poses.rig = string_or_empty(j, "rig", where);
    if (!out.poses.rig.empty() && !rig_name_problem(out.poses.rig).empty())
      throw Error(where + ".rig: " + rig_name_problem(out.poses.rig));
    out.poses.reference = string_or_empty(j, "reference", where);
    if (out.poses.reference.empty())
      throw Error(where + ".reference: missing");
    const json &ts = j["targets"];
    for (size_t i = 0; i < ts.size(); ++i)
      out.poses.targets.push_back(
          target_of(ts[i], where + ".targets[" + std::to_string(i) + "]"));
    if (j.contains("world_from_left"))
      out.poses.T_world_left =
          isometry_of(j["world_from_left"], where + ".world_from_left");
  } catch (const json::exception &e) {
    throw Error(where + ": " + e.what());
  }
  return out;
}

} // namespace poscom
