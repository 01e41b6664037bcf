#include "poscom/cell/handeye_result.h"

#include "poscom/cell/rotation.h"
#include "poscom/core/error.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace poscom {

using nlohmann::json;

namespace {

// Rounded to 1e-6 mm / 1e-9: far below the accuracy, short lines.
double rounded(double v, double step) { return std::round(v / step) * step; }

json matrix(const Eigen::Isometry3d &T) {
  json m = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c)
      row.push_back(rounded(T.matrix()(r, c), c == 3 ? 1e-6 : 1e-9));
    m.push_back(row);
  }
  return m;
}

json vec(const Eigen::Vector3d &v, double step) {
  return json::array(
      {rounded(v.x(), step), rounded(v.y(), step), rounded(v.z(), step)});
}

Eigen::Isometry3d parse_matrix(const json &j, const std::string &where) {
  if (!j.is_array() || j.size() != 4)
    throw Error(where + ": expected a 4x4 matrix (nested lists)");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4)
      throw Error(where + ": expected a 4x4 matrix (nested lists)");
    for (int c = 0; c < 4; ++c) {
      if (!j[r][c].is_number())
        throw Error(where + ": not a number");
      M(r, c) = j[r][c].get<double>();
    }
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if (!M.allFinite() ||
      (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-5 ||
      R.determinant() < 0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw Error(where + ": not a rigid transform");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation(R);
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

} // namespace

std::string handeye_result_json(const HandEyeResult &r, const HandEyeOptions &o,
                                const std::string &rig_frame) {
  json j;
  j["schema_version"] = 1;
  j["setup"] = handeye_setup_name(r.setup);
  j["rig_frame"] = rig_frame;
  const std::string xn = x_name(r.setup), yn = y_name(r.setup);
  j[yn] = matrix(r.Y);
  j[xn] = matrix(r.X);
  j[yn + "_sigma"] = {{"translation_mm", vec(r.Y_sigma_mm, 1e-6)},
                      {"rotation_deg", vec(r.Y_sigma_deg, 1e-7)}};
  j[xn + "_sigma"] = {{"translation_mm", vec(r.X_sigma_mm, 1e-6)},
                      {"rotation_deg", vec(r.X_sigma_deg, 1e-7)}};
  j["sigma_note"] =
      "per axis; translations in the parent frame, rotations about the "
      "child frame's axes";
  j["stations_used"] = r.used;
  json flagged = json::array(), stations = json::array();
  for (const auto &s : r.stations) {
    if (!s.used)
      flagged.push_back(s.label);
    stations.push_back({{"station", s.label},
                        {"used", s.used},
                        {"half_turn", s.half_turn},
                        {"position_mm", rounded(s.position_mm, 1e-5)},
                        {"rotation_deg", rounded(s.rotation_deg, 1e-6)},
                        {"reprojection_px",
                         r.reprojection ? json(rounded(s.reprojection_px, 1e-5))
                                        : json(nullptr)},
                        {"chi2", rounded(s.chi2, 1e-3)}});
  }
  j["stations_flagged"] = flagged;
  j["rms_position_mm"] = rounded(r.rms_position_mm, 1e-5);
  j["rms_rotation_deg"] = rounded(r.rms_rotation_deg, 1e-6);
  j["chi2_per_dof"] = rounded(r.chi2_per_dof, 1e-4);
  // What the solve minimised: the vertices' pixels or the poses.
  j["mode"] = r.reprojection ? "reprojection" : "poses";
  j["rms_reprojection_px"] = r.reprojection
                                 ? json(rounded(r.rms_reprojection_px, 1e-5))
                                 : json(nullptr);
  j["noise"] = {
      {"robot_sigma_mm", o.robot_sigma_mm},
      {"robot_sigma_deg", o.robot_sigma_deg},
      {"rig_sigma_mm", o.target_sigma_mm},
      {"rig_sigma_deg", o.target_sigma_deg},
      {"rig_depth_ratio", o.target_depth_ratio},
      {"stations_with_pose_covariance",
       r.reprojection ? json(nullptr) : json(r.pose_covariances_used)},
      {"pixel_sigma_px",
       r.reprojection ? json(rounded(r.pixel_sigma_px, 1e-6)) : json(nullptr)}};
  j["stations"] = stations;
  return j.dump(1);
}

HandEyeCalibration load_handeye_result(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open");
  json j;
  try {
    in >> j;
  } catch (const json::exception &e) {
    throw Error(path + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object() || !j.contains("setup") || !j["setup"].is_string())
    throw Error(path + ": no \"setup\" (not a poscom-handeye result)");
  HandEyeCalibration c;
  try {
    c.setup = parse_handeye_setup(j["setup"].get<std::string>());
  } catch (const Error &e) {
    throw Error(path + ": " + e.what());
  }
  for (const char *name : {x_name(c.setup), y_name(c.setup)})
    if (!j.contains(name))
      throw Error(path + ": no \"" + std::string(name) + "\"");
  if (j.contains("rig_frame") && j["rig_frame"].is_string())
    c.rig_frame = j["rig_frame"].get<std::string>();
  c.X = parse_matrix(j[x_name(c.setup)], path + ": " + x_name(c.setup));
  c.Y = parse_matrix(j[y_name(c.setup)], path + ": " + y_name(c.setup));
  return c;
}

void locate_in_base(LocatorOptions &lo, const HandEyeCalibration &c,
                    const std::string &source) {
  if (c.setup != HandEyeSetup::EyeToHand)
    throw Error(source + ": an eye-in-hand result: the rig moves with the "
                         "flange, its poses are not fixed in the base");
  lo.reference = c.rig_frame;
  lo.output_frame = "base";
  lo.T_output_reference = c.Y; // T_base_rig
}

} // namespace poscom
