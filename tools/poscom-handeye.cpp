// poscom-handeye: workcell calibration from robot flange poses and the rig's
// target poses: where the rig is in the robot base and the target on the
// flange (eye-to-hand), or the rig on the flange and the target in the base
// (eye-in-hand). Writes RESULT.json (lib/poscom/cell/handeye_result.h); a
// summary goes to stdout.
#include "cli_args.h"
#include "poscom/cell/handeye_result.h"
#include "poscom/cell/handeye_solver.h"
#include "poscom/cell/residual_plot.h"
#include "poscom/cell/station_files.h"
#include "poscom/cell/station_views.h"
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/stereo/stereo_model.h"

#include <cstdio>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <string>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-handeye",
    "--setup eye-to-hand|eye-in-hand --robot ROBOT.csv --poses POSES.jsonl "
    "--out RESULT.json [options]",
    "Workcell calibration (hand-eye / robot-world) from stations: one robot "
    "flange pose and one rig pose of the target per station. eye-to-hand: "
    "the rig is fixed and the target rides on the flange; gives T_base_rig "
    "and T_flange_target. eye-in-hand: the rig rides on the flange and the "
    "target is fixed; gives T_flange_rig and T_base_target. A closed-form "
    "start, then a joint robust refinement weighted by the rig's and the "
    "robot's noise; outlier stations are flagged and left out, too little "
    "motion is refused.\n\n"
    "The refinement minimises the pose errors, each weighted by the pose "
    "line's covariance (or by the --rig-sigma-* and --rig-depth-ratio "
    "options when given or when a line has none). With --calibration and "
    "--detections it minimises the "
    "reprojection error of the target's 8 vertices in both views instead "
    "(docs/handeye.md).\n\n"
    "The target's half-turn symmetry is resolved per station inside the "
    "solve; the result uses the labelling most stations have. A summary "
    "goes to stdout.",
    "poscom-handeye --setup eye-to-hand --robot robot.csv --poses "
    "poses.jsonl \\\n"
    "    --target-id 3 --rotation rotvec --out handeye.json",
    "0 done; 1 a file or its data (bad rows, too little motion, stations "
    "that do not fit); 2 the command line (one line naming the option)."};

struct Args {
  std::string robot, poses, out, plot, calibration, detections, catalog;
  int target_id = -1;
  RotationFormat rotation = RotationFormat::Quaternion;
  double time_tolerance_s = 0.02;
  HandEyeOptions o;
  bool setup_given = false;
};

double positive(ArgReader &args) {
  const double v = args.number();
  if (!(v > 0))
    throw UsageError(args.arg() + ": must be > 0");
  return v;
}

// A rig noise option: given, the sigma options replace the pose lines'
// covariances (HandEyeOptions::use_pose_covariance).
std::function<void(ArgReader &)> rig_noise(Args &a, double &field) {
  return [&a, &field](ArgReader &r) {
    field = positive(r);
    a.o.use_pose_covariance = false;
  };
}

std::vector<Option> options(Args &a) {
  return {
      {"--setup", "eye-to-hand|eye-in-hand",
       "where the rig is: fixed (eye-to-hand) or on the flange (eye-in-hand); "
       "required",
       [&](ArgReader &r) {
         const std::string v = r.value();
         try {
           a.o.setup = parse_handeye_setup(v);
         } catch (const Error &e) {
           throw UsageError(std::string("--setup: ") + e.what());
         }
         a.setup_given = true;
       }},
      {"--robot", "ROBOT.csv",
       "flange in base, mm, one row per station; header "
       "frame,x_mm,y_mm,z_mm,<rotation columns> (or time_s instead of "
       "frame); required",
       [&](ArgReader &r) { a.robot = r.value(); }},
      {"--poses", "POSES.jsonl",
       "pose JSON lines (poscom-locate, poscomjson), one per station in "
       "order, or paired by frame / time; required",
       [&](ArgReader &r) { a.poses = r.value(); }},
      {"--target-id", "N",
       "the target to use (default: the line's only target)",
       [&](ArgReader &r) { a.target_id = r.integer(0, 1000000); }},
      {"--rotation", "quat|rotvec|kuka|fanuc",
       "robot rotation columns: quat qw,qx,qy,qz | rotvec rx,ry,rz (rad, "
       "UR) | kuka a_deg,b_deg,c_deg (Rz Ry Rx) | fanuc w_deg,p_deg,r_deg "
       "(Rz(r) Ry(p) Rx(w)) (default: quat)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         try {
           a.rotation = parse_rotation_format(v);
         } catch (const Error &e) {
           throw UsageError(std::string("--rotation: ") + e.what());
         }
       }},
      {"--time-tolerance-s", "S",
       "pairing by time_s: largest gap between a robot row and a pose line "
       "(s, default: 0.02)",
       [&](ArgReader &r) { a.time_tolerance_s = positive(r); }},
      {"--robot-sigma-mm", "S",
       "robot repeatability, rms 3-D (mm, default: "
       "0.03)",
       [&](ArgReader &r) { a.o.robot_sigma_mm = positive(r); }},
      {"--robot-sigma-deg", "S",
       "robot orientation noise (deg, default: "
       "0.005)",
       [&](ArgReader &r) { a.o.robot_sigma_deg = positive(r); }},
      {"--rig-sigma-mm", "S",
       "rig target position noise, rms 3-D (mm, default: 0.03); given, it "
       "replaces the pose lines' covariances",
       rig_noise(a, a.o.target_sigma_mm)},
      {"--rig-sigma-deg", "S",
       "rig target orientation noise (deg, default: 0.03); given, it "
       "replaces the pose lines' covariances",
       rig_noise(a, a.o.target_sigma_deg)},
      {"--rig-depth-ratio", "R",
       "rig noise along the line of sight / across it (default: 3); given, "
       "it replaces the pose lines' covariances",
       rig_noise(a, a.o.target_depth_ratio)},
      {"--calibration", "FILE",
       "the rig's stereo calibration (the one the poses were located with); "
       "with --detections: solve on the vertices' reprojection",
       [&](ArgReader &r) { a.calibration = r.value(); }},
      {"--detections", "FILE",
       "detection JSON lines of both views (poscomdetect / poscom-detect "
       "--view), paired with the pose lines by frame; needs --calibration",
       [&](ArgReader &r) { a.detections = r.value(); }},
      {"--catalog", "FILE",
       "target catalog for the vertices' geometry (default: the thesis's "
       "seven targets)",
       [&](ArgReader &r) { a.catalog = r.value(); }},
      {"--pixel-sigma-px", "S",
       "reprojection mode: vertex noise per coordinate (px, default: from "
       "the stations' own pose fits)",
       [&](ArgReader &r) { a.o.pixel_sigma_px = positive(r); }},
      {"--huber", "K", "robust loss threshold (sigmas, default: 3)",
       [&](ArgReader &r) { a.o.huber_k = positive(r); }},
      {"--outlier-chi2", "C",
       "flag a station above this chi-square, 6 dof (default: 22.46)",
       [&](ArgReader &r) { a.o.outlier_chi2 = positive(r); }},
      {"--min-rotation-deg", "D",
       "least rms rotation about a second axis (deg, default: 3)",
       [&](ArgReader &r) { a.o.motion.min_second_axis_deg = positive(r); }},
      {"--out", "RESULT.json",
       "4x4 row-major matrices (mm), their sigmas, per-station residuals, "
       "stations used and flagged; required",
       [&](ArgReader &r) { a.out = r.value(); }},
      {"--plot", "FILE.png", "per-station residual bars (default: none)",
       [&](ArgReader &r) { a.plot = r.value(); }},
  };
}

// false after --help.
bool parse(int argc, char **argv, Args &a) {
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return false;
  if (!a.setup_given || a.robot.empty() || a.poses.empty() || a.out.empty())
    throw UsageError("need --setup, --robot, --poses and --out (see --help)");
  if (a.calibration.empty() != a.detections.empty())
    throw UsageError("--calibration and --detections go together");
  if (a.calibration.empty() && (!a.catalog.empty() || a.o.pixel_sigma_px > 0))
    throw UsageError("--catalog and --pixel-sigma-px are for the "
                     "reprojection mode: give --calibration and --detections");
  return true;
}

void print_summary(const HandEyeResult &r) {
  auto show = [](const char *name, const Eigen::Isometry3d &T,
                 const Eigen::Vector3d &s_mm, const Eigen::Vector3d &s_deg) {
    const Eigen::Vector3d t = T.translation();
    std::printf("%s: position %.4f %.4f %.4f mm (sigma %.4f %.4f %.4f mm, "
                "%.5f %.5f %.5f deg)\n",
                name, t.x(), t.y(), t.z(), s_mm.x(), s_mm.y(), s_mm.z(),
                s_deg.x(), s_deg.y(), s_deg.z());
  };
  show(y_name(r.setup), r.Y, r.Y_sigma_mm, r.Y_sigma_deg);
  show(x_name(r.setup), r.X, r.X_sigma_mm, r.X_sigma_deg);
  int half = 0;
  for (const auto &s : r.stations)
    half += s.half_turn;
  std::printf("stations: %d used, %d flagged, %d in the other half-turn "
              "labelling; rms %.4f mm %.5f deg, chi2/dof %.3f\n",
              r.used, r.flagged, half, r.rms_position_mm, r.rms_rotation_deg,
              r.chi2_per_dof);
  if (r.reprojection)
    std::printf("solved on the vertices' reprojection: rms %.4f px, pixel "
                "noise %.4f px per coordinate\n",
                r.rms_reprojection_px, r.pixel_sigma_px);
  for (const auto &s : r.stations)
    if (!s.used)
      std::printf("flagged %s: %.3f mm %.4f deg off (chi2 %.1f)\n",
                  s.label.c_str(), s.position_mm, s.rotation_deg, s.chi2);
}

int run(int argc, char **argv) {
  Args a;
  if (!parse(argc, argv, a))
    return 0;
  const auto robot = load_robot_csv(a.robot, a.rotation);
  int skipped = 0;
  const auto obs = load_target_poses(a.poses, a.target_id, &skipped);
  if (skipped)
    std::fprintf(stderr, "poscom-handeye: %d pose lines without the target\n",
                 skipped);
  if (obs.empty())
    throw Error(a.poses + ": no pose line has the target");
  for (const auto &ob : obs)
    if (ob.reference != obs[0].reference)
      throw Error(a.poses + ":" + std::to_string(ob.line) + ": reference '" +
                  ob.reference + "' differs from '" + obs[0].reference +
                  "' of the first line");
  auto stations = pair_stations(robot, obs, a.time_tolerance_s);
  std::shared_ptr<const StereoModel> model;
  if (!a.calibration.empty()) {
    model = load_stereo_calibration(a.calibration);
    a.o.rig = {model.get(), model_from_rig(*model, obs[0].reference)};
    const Catalog catalog =
        a.catalog.empty() ? Catalog::thesis_default() : load_catalog(a.catalog);
    attach_station_views(stations, a.detections, a.target_id, catalog, a.o.rig);
  }
  const HandEyeResult r = solve_handeye(stations, a.o);
  std::ofstream out(a.out);
  out << handeye_result_json(r, a.o, obs[0].reference) << "\n";
  if (!out)
    throw Error(a.out + ": cannot write");
  if (!a.plot.empty() && !cv::imwrite(a.plot, plot_station_residuals(r)))
    throw Error(a.plot + ": cannot write the plot");
  print_summary(r);
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-handeye", [&] { return run(argc, argv); });
}
