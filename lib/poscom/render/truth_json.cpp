#include "poscom/render/scene.h"

#include <nlohmann/json.hpp>

namespace poscom {

namespace {

using json = nlohmann::json;

json matrix_rows(const Eigen::MatrixXd &m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c)
      row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

json point(const Eigen::VectorXd &p) {
  json a = json::array();
  for (int i = 0; i < p.size(); ++i)
    a.push_back(p[i]); // NaN (behind the camera) becomes null
  return a;
}

json camera_json(const RenderCamera &c, const char *name) {
  return {{"view", name},
          {"image_width", c.intrinsics.width},
          {"image_height", c.intrinsics.height},
          {"K", matrix_rows(c.intrinsics.K)},
          {"D", point(c.intrinsics.D)},
          {"T_cam_world", matrix_rows(c.T_cam_world.matrix())}};
}

const char *view_name(size_t v) {
  return v == 0 ? "left" : v == 1 ? "right" : "other";
}

json scene_json(const Scene &scene) {
  json doc;
  doc["cameras"] = json::array();
  for (size_t v = 0; v < scene.cameras.size(); ++v)
    doc["cameras"].push_back(camera_json(scene.cameras[v], view_name(v)));
  if (scene.cameras.size() >= 2) {
    const Eigen::Isometry3d T = right_from_left(scene);
    doc["stereo"] = {{"R", matrix_rows(T.linear())},
                     {"T", point(T.translation())}};
  }
  std::vector<std::vector<TargetTruth>> truth;
  for (size_t v = 0; v < scene.cameras.size(); ++v)
    truth.push_back(project_truth(scene, int(v)));
  const Eigen::Isometry3d T_left_world = scene.cameras.empty()
                                             ? Eigen::Isometry3d::Identity()
                                             : scene.cameras[0].T_cam_world;
  doc["targets"] = json::array();
  for (size_t i = 0; i < scene.targets.size(); ++i) {
    const RenderTarget &t = scene.targets[i];
    json jt = {{"id", t.id},
               {"ratio", t.ratio},
               {"T_world_target", matrix_rows(t.T_world_target.matrix())},
               {"center_world_mm", point(t.T_world_target.translation())},
               {"center_left_mm",
                point(T_left_world * t.T_world_target.translation())}};
    json vw = json::array(), vl = json::array();
    for (const auto &v : t.geometry.vertices_mm()) {
      vw.push_back(point(t.T_world_target * v));
      vl.push_back(point(T_left_world * t.T_world_target * v));
    }
    jt["vertices_world_mm"] = vw;
    jt["vertices_left_mm"] = vl;
    json views = json::object();
    for (size_t v = 0; v < truth.size(); ++v) {
      const TargetTruth &tr = truth[v][i];
      json px = json::array();
      for (const auto &p : tr.vertices_px)
        px.push_back(point(p));
      views[view_name(v)] = {{"vertices_px", px},
                             {"center_px", point(tr.center_px)},
                             {"in_view", tr.in_view},
                             {"facing", tr.facing}};
    }
    jt["views"] = views;
    doc["targets"].push_back(jt);
  }
  return doc;
}

} // namespace

std::string truth_json(const Scene &scene) { return scene_json(scene).dump(); }

std::string truth_json(const Scene &scene, int frame) {
  json doc = scene_json(scene);
  doc["frame"] = frame;
  return doc.dump();
}

} // namespace poscom
