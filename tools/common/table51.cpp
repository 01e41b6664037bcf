#include "table51.h"
#include "poscom/core/facing_pose.h"

#include "poscom/core/error.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/dlt_calibration.h"
#include "poscom/stereo/locator.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace poscom {

namespace {

constexpr int kTargetId = 1; // thesis catalog id used for every pose

RenderCamera thesis_camera(const Table51Options &o, double x_mm, double dcx) {
  RenderCamera c;
  PinholeCamera &k = c.intrinsics;
  k.width = 768;
  k.height = 494;
  // PULNiX TM-7CN: 8.4 um x 9.8 um cells, hence fx != fy.
  k.K << o.focal_length_mm / 0.0084, 0, 383.5 + dcx, 0,
      o.focal_length_mm / 0.0098, 246.5 - dcx, 0, 0, 1;
  k.D << o.k1, 0.2 * o.k1 * o.k1, 0, 0, 0;
  const Eigen::Vector3d C(x_mm, 0, 0);
  const Eigen::Vector3d z = (o.aim_mm - C).normalized();
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z * z.x()).normalized();
  Eigen::Matrix3d R_world_cam;
  R_world_cam << x, z.cross(x), z;
  c.T_cam_world.linear() = R_world_cam.transpose();
  c.T_cam_world.translation() = -R_world_cam.transpose() * C;
  return c;
}

Scene thesis_scene(const Table51Options &o) {
  Scene s;
  s.cameras = {thesis_camera(o, -o.baseline_mm / 2, 3.0),
               thesis_camera(o, o.baseline_mm / 2, -4.0)};
  s.conditions.read_noise_dn = o.read_noise_dn;
  return s;
}

void place_target(Scene &s, const Eigen::Isometry3d &T) {
  const CatalogEntry e = *Catalog::thesis_default().find(kTargetId);
  RenderTarget t;
  t.id = e.id;
  t.ratio = e.ratio;
  t.geometry = e.geometry;
  t.T_world_target = T;
  s.targets = {t};
}

// The target's vertices in one view: detected (labelled to match the
// truth, as the operator knew which physical corner the CMM probed) or
// projected with noise. false when not found.
bool view_vertices(const Scene &s, int view, const Table51Options &o,
                   std::mt19937 &rng, TargetDetection &out) {
  const auto truth = project_truth(s, view);
  if (truth.empty() || !truth[0].in_view)
    return false;
  if (!o.render) {
    std::normal_distribution<double> n(0, o.pixel_noise_px);
    out.id = kTargetId;
    for (int i = 0; i < 8; ++i)
      out.vertices_px[i] =
          truth[0].vertices_px[i] + Eigen::Vector2d(n(rng), n(rng));
    return true;
  }
  const Detector det(Catalog::thesis_default());
  const ViewDetections d = det.detect(render_view(s, view).image);
  for (const auto &t : d.targets) {
    if (t.id != kTargetId || (t.center_px - truth[0].center_px).norm() > 5.0)
      continue;
    out = t;
    double e_id = 0, e_ht = 0;
    for (int i = 0; i < 8; ++i) {
      e_id += (t.vertices_px[i] - truth[0].vertices_px[i]).norm();
      e_ht += (t.vertices_px[TargetGeometry::kHalfTurn[i]] -
               truth[0].vertices_px[i])
                  .norm();
    }
    if (e_ht < e_id)
      for (int i = 0; i < 8; ++i)
        out.vertices_px[i] = t.vertices_px[TargetGeometry::kHalfTurn[i]];
    return true;
  }
  return false;
}

std::vector<Correspondence> collect(const Table51Options &o,
                                    Table51Result &res) {
  std::mt19937 rng(uint32_t(o.seed));
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> cmm(0, o.cmm_sigma_mm);
  std::vector<Correspondence> c;
  Scene s = thesis_scene(o);
  const auto model = TargetGeometry{}.vertices_mm();
  for (int k = 0; k < o.calibration_poses; ++k) {
    // Heights stratified over the range so that every depth is sampled.
    const double z = o.z_min_mm + (o.z_max_mm - o.z_min_mm) *
                                      (k + 0.5 + 0.4 * u(rng)) /
                                      o.calibration_poses;
    const Eigen::Vector3d p(o.aim_mm.x() + o.volume_half_x_mm * u(rng),
                            o.aim_mm.y() + o.volume_half_y_mm * u(rng), z);
    const Eigen::Isometry3d T =
        facing_pose(p, 30 * u(rng), 5 * u(rng), 5 * u(rng));
    place_target(s, T);
    s.conditions.seed = o.seed * 1000 + uint64_t(k);
    TargetDetection d[2];
    const bool seen =
        view_vertices(s, 0, o, rng, d[0]) && view_vertices(s, 1, o, rng, d[1]);
    if (o.progress)
      o.progress(k + 1, o.calibration_poses);
    if (!seen)
      continue;
    ++res.calibration_poses_used;
    for (int corner : TargetGeometry::kExternalCorners) {
      Correspondence q;
      q.world_mm =
          T * model[corner] + Eigen::Vector3d(cmm(rng), cmm(rng), cmm(rng));
      q.px[0] = d[0].vertices_px[corner];
      q.px[1] = d[1].vertices_px[corner];
      q.frame = k;
      q.id = kTargetId;
      q.vertex = corner;
      c.push_back(q);
    }
  }
  return c;
}

} // namespace

std::vector<Table51Row> load_table51_csv(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot read file");
  return parse_table51_csv(in, path);
}

std::vector<Table51Row> parse_table51_csv(std::istream &in,
                                          const std::string &path) {
  std::vector<Table51Row> rows;
  std::string line;
  bool header = false;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#')
      continue;
    if (!header) {
      header = true;
      continue;
    }
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ','))
      v.push_back(std::strtod(cell.c_str(), nullptr));
    if (v.size() < 13)
      throw Error(path + ": line " + std::to_string(n) +
                  ": expected 13 columns (case, true, ruler, vernier, cmm)");
    Table51Row r;
    r.case_number = int(v[0]);
    r.true_mm = {v[1], v[2], v[3]};
    r.thesis_cmm_mm = {v[10], v[11], v[12]};
    rows.push_back(r);
  }
  if (rows.empty())
    throw Error(path + ": no rows");
  return rows;
}

Table51Result simulate_table51(std::vector<Table51Row> cases,
                               const Table51Options &o) {
  Table51Result res;
  const auto corr = collect(o, res);
  res.calibration_points = int(corr.size());
  CalibrationOptions co;
  co.image_width = 768;
  co.image_height = 494;
  co.lens_order = o.lens_order;
  co.dlt_lens = o.dlt_lens;
  const DltCalibration cal = calibrate_dlt(corr, co, "table 5.1 calibration");
  res.calibration = cal.report;
  res.model = cal.params;
  res.correspondences = corr;
  auto model = std::make_shared<DltStereoModel>(cal.params);
  const Locator loc(model, Catalog::thesis_default());
  std::mt19937 rng(uint32_t(o.seed) + 7);
  Scene s = thesis_scene(o);
  double ss = 0, ss_thesis = 0;
  int n = 0;
  for (Table51Row &r : cases) {
    place_target(s, facing_pose(r.true_mm, 0, 0, 0));
    s.conditions.seed = o.seed * 7919 + uint64_t(r.case_number);
    res.case_scenes.push_back(s);
    ViewDetections v[2];
    for (int view = 0; view < 2; ++view) {
      TargetDetection d;
      if (view_vertices(s, view, o, rng, d))
        v[view].targets.push_back(d);
    }
    const FramePoses poses = loc.locate(v[0], v[1]);
    if (poses.targets.empty())
      continue;
    r.located = true;
    r.computed_mm = poses.targets[0].position_mm();
    ss += (r.computed_mm - r.true_mm).squaredNorm();
    ss_thesis += (r.thesis_cmm_mm - r.true_mm).squaredNorm();
    ++n;
  }
  res.rows = cases;
  res.rms_mm = n ? std::sqrt(ss / n) : INFINITY;
  res.thesis_cmm_rms_mm = n ? std::sqrt(ss_thesis / n) : INFINITY;
  return res;
}

std::string format_table51(const Table51Result &r) {
  std::ostringstream o;
  char b[256];
  o << "Table 5.1 (simulated): true position vs computed, mm\n";
  o << "case | true position      | computed (this run)          | error  | "
       "thesis CMM coeffs           | error\n";
  for (const auto &row : r.rows) {
    const auto &t = row.true_mm, &c = row.computed_mm, &h = row.thesis_cmm_mm;
    if (row.located)
      std::snprintf(b, sizeof b,
                    "%4d | (%3.0f, %3.0f, %3.0f)    | (%8.3f, %8.3f, %8.3f) | "
                    "%6.3f | (%6.2f, %6.2f, %6.2f) | %5.2f\n",
                    row.case_number, t.x(), t.y(), t.z(), c.x(), c.y(), c.z(),
                    (c - t).norm(), h.x(), h.y(), h.z(), (h - t).norm());
    else
      std::snprintf(
          b, sizeof b,
          "%4d | (%3.0f, %3.0f, %3.0f)    | not located                  "
          "|        | (%6.2f, %6.2f, %6.2f) | %5.2f\n",
          row.case_number, t.x(), t.y(), t.z(), h.x(), h.y(), h.z(),
          (h - t).norm());
    o << b;
  }
  std::snprintf(b, sizeof b,
                "RMS  |                    |                              | "
                "%6.3f |                          | %5.2f\n",
                r.rms_mm, r.thesis_cmm_rms_mm);
  o << b;
  std::snprintf(b, sizeof b,
                "calibration: %d corners from %d target poses; rms %.4f / "
                "%.4f px\n",
                r.calibration_points, r.calibration_poses_used,
                r.calibration.cameras[0].rms_px,
                r.calibration.cameras[1].rms_px);
  o << b;
  return o.str();
}

} // namespace poscom
