// Thesis table 5.1 in simulation (5.4): two 768x494 cameras ~600-650 mm
// above the targets, a DLT calibration from the 4 external corners of a
// target placed at CMM-known poses through the volume (5.2.3), then the six
// test positions of the table located with that calibration.
//
// World frame as in the thesis (5.2.3): origin at the level of the cameras,
// midway between them, x along the baseline, z toward the targets (mm).
// Uses the renderer and the detector (or projected corners with noise).
#pragma once

#include "poscom/render/scene.h"
#include "poscom/stereo/calibration_report.h"
#include "poscom/stereo/dlt_model.h"

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <istream>
#include <string>
#include <vector>

namespace poscom {

struct Table51Options {
  /// Rig: baseline (mm), focal length (mm) on the PULNiX TM-7CN's
  /// 8.4 x 9.8 um pixels, radial distortion k1, aim point of both cameras.
  double baseline_mm = 200.0;
  double focal_length_mm = 12.0;
  double k1 = -0.1;
  Eigen::Vector3d aim_mm = Eigen::Vector3d(25, 145, 625);
  /// Calibration: target poses spread over the volume (x, y around the aim
  /// point, z stand-off range), 4 external corners each as the thesis did.
  int calibration_poses = 40;
  double volume_half_x_mm = 90.0;
  double volume_half_y_mm = 60.0;
  double z_min_mm = 560.0;
  double z_max_mm = 700.0;
  /// CMM error on each measured corner (mm, per axis; thesis: 3-7 um).
  double cmm_sigma_mm = 0.005;
  /// true: render and detect; false: project corners and add pixel noise.
  bool render = true;
  double pixel_noise_px = 0.05; // only when render == false
  double read_noise_dn = 1.0;   // sensor noise of the renders
  /// DLT lens polynomial order (3 = thesis).
  int lens_order = 3;
  /// The DLT's lens: the thesis's polynomial or a Brown lens (the form of
  /// the rendered one).
  DltLens dlt_lens = DltLens::kPolynomial;
  uint64_t seed = 1;
  /// Called after each calibration pose (done, calibration_poses); the tool
  /// draws its progress line with it.
  std::function<void(int, int)> progress;
};

struct Table51Row {
  int case_number = 0;
  Eigen::Vector3d true_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d thesis_cmm_mm = Eigen::Vector3d::Zero();
  bool located = false;
  Eigen::Vector3d computed_mm = Eigen::Vector3d::Zero();
};

struct Table51Result {
  std::vector<Table51Row> rows;
  /// RMS over the located cases of |computed - true| (mm), and the same
  /// figure for the thesis's CMM column.
  double rms_mm = 0.0;
  double thesis_cmm_rms_mm = 0.0;
  int calibration_points = 0;
  int calibration_poses_used = 0;
  CalibrationReport calibration;
  DltStereo model;
  /// The calibration's corners with their (CMM-measured) world points.
  std::vector<Correspondence> correspondences;
  /// The scene of each case as it was located (one target, its noise
  /// seed), in the order of `rows`: render_view() gives its frames.
  std::vector<Scene> case_scenes;
};

/// Rows of a table 5.1 CSV (tests/data/thesis/table_5_1_positions.csv):
/// true and CMM columns. `path` names the text in messages.
std::vector<Table51Row> load_table51_csv(const std::string &path);
std::vector<Table51Row> parse_table51_csv(std::istream &in,
                                          const std::string &path);

/// Run the simulation for the given cases. Throws poscom::Error when the
/// calibration cannot be fitted (too few corners detected).
Table51Result simulate_table51(std::vector<Table51Row> cases,
                               const Table51Options &opts = {});

/// Laid out like table 5.1: case, true position, computed, thesis CMM.
std::string format_table51(const Table51Result &r);

} // namespace poscom
