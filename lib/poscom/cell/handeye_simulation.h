// A simulated workcell for hand-eye tests and benches: a UR5 places a
// target on its flange in view of a fixed stereo rig (eye-to-hand) or
// carries the rig over a fixed target (eye-in-hand). The rig sees the target
// from about 1 m, tilted up to tilt_max_deg from face-on, at any yaw; the
// robot reports its flange with repeatability noise and the rig reports the
// target with stereo pose noise, some stations in the other labelling of the
// half-turn symmetry.
#pragma once

#include "poscom/cell/handeye_model.h"
#include "poscom/cell/robot_arm.h"
#include "poscom/cell/station_files.h"
#include "poscom/stereo/stereo_model.h"

#include <memory>
#include <optional>
#include <random>
#include <vector>

namespace poscom {

struct HandEyeSimOptions {
  HandEyeSetup setup = HandEyeSetup::EyeToHand;
  int stations = 20;
  unsigned seed = 1;
  double distance_mm = 1000; ///< rig to the middle of the stations
  /// Target positions +- these across and along the view: the common view
  /// of the project's default rig (1280x1024, f = 1500 px, 300 mm baseline)
  /// at 1 m is about 800 x 680 mm; stations keep 50 mm inside it, and
  /// 750-1250 mm away.
  double lateral_x_mm = 300, lateral_y_mm = 250;
  double depth_mm = 250;
  double tilt_max_deg = 35; ///< from face-on, about any in-plane axis
  double tilt_min_deg = 0;  ///< stations tilted at least this much
  /// Noise as the rms magnitude of the 3-D error, as accuracies are quoted
  /// (0.03 mm: each axis 0.03 / sqrt(3)); HandEyeOptions uses the same.
  double robot_sigma_mm = 0.03, robot_sigma_deg = 0.005;
  double target_sigma_mm = 0.03, target_sigma_deg = 0.03;
  /// Rig position noise along the viewing ray / across it (rig_noise.h).
  double target_depth_ratio = 3;
  int half_turn_stations = 8; ///< reported in the other labelling
  int outlier_stations = 0;   ///< robot position off by outlier_mm
  double outlier_mm = 5;
  /// Degenerate motion: every station only yaws about the target normal.
  bool single_axis = false;
  /// > 0: the rig measures instead of having pose noise. The target's 8
  /// vertices are projected into the two views of the default cell's rig
  /// (make_default_cell: 1280x1024, f 1500 px, 300 mm baseline, lens
  /// distortion) with this noise per vertex (px, rms of the 2-D error), and
  /// the pose is the project's stereo fit of them (triangulation, rigid
  /// fit, reprojection refinement) with the fit's covariance, as a pose line
  /// has it. The stations carry their pixels (StationViews) and keep every
  /// vertex 5 px inside both images. target_sigma_* are then unused.
  double vertex_sigma_px = 0;
  /// Fixed targets elsewhere in the rig's view (vertex_sigma_px > 0 only),
  /// measured once each like a station's target: to check what a fixture
  /// located through the result in the robot base is worth.
  int fixture_targets = 0;
};

struct HandEyeSim {
  std::vector<Station> stations;
  std::vector<JointAngles> joints;
  Eigen::Isometry3d X_true, Y_true; ///< see handeye_model.h
  std::vector<bool> half_turn, outlier;
  /// The true T_rig_target per station (in the labelling of the truth).
  std::vector<Eigen::Isometry3d> T_rig_target_true;
  /// The rig's calibration (the truth) when vertex_sigma_px > 0.
  std::shared_ptr<const StereoModel> rig;
  /// The fixtures as the rig measured them (T_rig_target, covariance,
  /// views) and their true T_rig_target.
  std::vector<Station> fixtures;
  std::vector<Eigen::Isometry3d> fixtures_rig_true;
};

/// The rig's measurement of a target truly at T_rig_target: its 8 vertices
/// projected into both views with `sigma_px` noise (rms of the 2-D error),
/// and the project's stereo fit of them with the fit's covariance. nullopt
/// when a vertex is within 5 px of an image's border or the fit fails.
std::optional<Station> measure_in_rig(const StereoModel &rig,
                                      const Eigen::Isometry3d &T_rig_target,
                                      double sigma_px, std::mt19937 &rng);

HandEyeSim simulate_handeye(const HandEyeSimOptions &o);

} // namespace poscom
