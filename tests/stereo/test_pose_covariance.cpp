// The pose covariance from the fit's residuals against the errors it
// describes: the default cell rendered with many noise seeds, each target's
// position and rotation error compared with its predicted sigma (the
// normalised error squared, NEES, is 3 on average for a right 3-dof
// covariance). Also: the quaternion equals the rotation matrix, and a
// change of reference turns the covariance with the pose.
#include "calib_fixtures.h"
#include "poscom/core/error.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_calibration.h"
#include "poscom/stereo/stereo_model.h"
#include "test_env.h"
#include "true_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>

using namespace poscom;

namespace {

// Rotation vector of R_est * R_true^T (left perturbation, reference frame),
// the half turn of the plain target taken as the nearer labelling.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d &est,
                               const Eigen::Matrix3d &truth) {
  const Eigen::Matrix3d half =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d best;
  double best_angle = 1e9;
  for (const Eigen::Matrix3d &t : {truth, Eigen::Matrix3d(truth * half)}) {
    const Eigen::AngleAxisd aa(est * t.transpose());
    if (aa.angle() < best_angle) {
      best_angle = aa.angle();
      best = aa.angle() * aa.axis();
    }
  }
  return best;
}

struct Consistency {
  int samples = 0;
  double nees_position = 0, nees_rotation = 0; // sums
  double err2_position = 0, var_position = 0;  // sums: |e|^2, trace(C)
  double err2_rotation = 0, var_rotation = 0;
};

} // namespace

TEST(PoseCovariance, PredictsTheErrorsOfRenderedPoses) {
  const int seeds = std::max(4, 20 / test::kInstrumentedDivisor);
  Consistency c;
  for (int k = 0; k < seeds; ++k) {
    Scene scene = make_default_cell();
    scene.conditions.read_noise_dn = 1.0;
    scene.conditions.blur_sigma_px = 0.6;
    scene.conditions.seed = uint64_t(100 + k);
    const auto model = test::true_model(scene);
    ViewDetections det[2];
    std::vector<TargetTruth> truth;
    for (int v = 0; v < 2; ++v) {
      const RenderedView rv = render_view(scene, v);
      DetectorOptions o;
      o.camera = scene.cameras[v].intrinsics;
      det[v] = Detector(Catalog::thesis_default(), o).detect(rv.image);
    }
    const FramePoses poses =
        Locator(model, Catalog::thesis_default()).locate(det[0], det[1]);
    ASSERT_EQ(poses.reference, "left-camera");
    for (const TargetPose &p : poses.targets) {
      const RenderTarget *t = nullptr;
      for (const auto &r : scene.targets)
        if (r.id == p.id)
          t = &r;
      ASSERT_NE(t, nullptr);
      ASSERT_TRUE(p.covariance);
      const Eigen::Isometry3d T_true =
          scene.cameras[0].T_cam_world * t->T_world_target;
      const Eigen::Vector3d ep = p.position_mm() - T_true.translation();
      const Eigen::Vector3d er = rotation_error(p.rotation(), T_true.linear());
      const Eigen::Matrix3d Cp = p.covariance->topLeftCorner<3, 3>();
      const Eigen::Matrix3d Cr = p.covariance->bottomRightCorner<3, 3>();
      c.nees_position += ep.dot(Cp.ldlt().solve(ep));
      c.nees_rotation += er.dot(Cr.ldlt().solve(er));
      c.err2_position += ep.squaredNorm();
      c.var_position += Cp.trace();
      c.err2_rotation += er.squaredNorm();
      c.var_rotation += Cr.trace();
      ++c.samples;
      // The quaternion is the matrix.
      EXPECT_LT((p.quaternion().toRotationMatrix() - p.rotation()).norm(),
                1e-12);
      EXPECT_GE(p.quaternion().w(), 0);
    }
  }
  const double n = c.samples;
  const double ratio_p = std::sqrt(c.err2_position / c.var_position);
  const double ratio_r = std::sqrt(c.err2_rotation / c.var_rotation);
  std::printf("[ figures  ] %d poses: mean NEES position %.2f, rotation %.2f "
              "(3 for a right covariance); RMS error / predicted sigma: "
              "position %.2f (%.4f / %.4f mm), rotation %.2f (%.4f / %.4f "
              "deg)\n",
              c.samples, c.nees_position / n, c.nees_rotation / n, ratio_p,
              std::sqrt(c.err2_position / n), std::sqrt(c.var_position / n),
              ratio_r, std::sqrt(c.err2_rotation / n) * 180 / M_PI,
              std::sqrt(c.var_rotation / n) * 180 / M_PI);
  EXPECT_GE(c.samples, 6 * seeds);
  // A covariance that is off by less than 2x in sigma either way.
  EXPECT_GT(ratio_p, 0.5);
  EXPECT_LT(ratio_p, 2.0);
  EXPECT_GT(ratio_r, 0.5);
  EXPECT_LT(ratio_r, 2.0);
}

TEST(PoseCovariance, TurnsWithTheReference) {
  TargetPose p;
  p.T_ref_target.translation() = Eigen::Vector3d(1, 2, 3);
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
  C.diagonal() << 4, 1, 1, 1e-6, 1e-6, 4e-6; // sigma x 2 mm, rz 2 mrad
  p.covariance = C;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = Eigen::Vector3d(100, 0, 0);
  move_pose(p, T);
  // x -> y under the quarter turn about z; rz stays.
  EXPECT_NEAR((*p.covariance)(1, 1), 4, 1e-12);
  EXPECT_NEAR((*p.covariance)(0, 0), 1, 1e-12);
  EXPECT_NEAR((*p.covariance)(5, 5), 4e-6, 1e-18);
  EXPECT_NEAR((*p.covariance)(4, 4), 1e-6, 1e-18);
  EXPECT_NEAR(p.position_mm().x(), 98, 1e-12);
}

// Detections without pixel noise located with a calibration fitted from
// noisy correspondences: every error is the calibration's. The residuals
// cannot see it; the calibration's predicted sigma, in the file and added
// by the locator, must describe it.
TEST(PoseCovariance, CalibrationSigmaCoversTheCalibrationError) {
  const PinholeStereoModel rig(
      test::make_rig(300, 1500, 1280, 1024, -0.15, 1500));
  double err2 = 0, var_with = 0, var_without = 0, sigma_sum = 0;
  int n = 0, calibrations = 0, not_located = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    const auto data = test::project_points(
        rig, test::box_points(60, {-500, -500, 1000}, {500, 500, 2000}, seed),
        0.5, seed + 100);
    CalibrationOptions o;
    o.image_width = rig.image_width();
    o.image_height = rig.image_height();
    const PinholeCalibration cal = calibrate_pinhole(data, o);
    auto with_sigma = std::make_shared<PinholeStereoModel>(cal.params);
    with_sigma->set_calibration_sigma_mm(cal.report.predicted_median_mm);
    const auto bare = std::make_shared<PinholeStereoModel>(cal.params);
    sigma_sum += cal.report.predicted_median_mm;
    ++calibrations;
    for (int k = 0; k < 6; ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(0.2 * k, Eigen::Vector3d::UnitZ()))
                       .toRotationMatrix();
      T.translation() =
          Eigen::Vector3d(-250 + 100 * k, 60.0 * (k % 3) - 60, 1200 + 120 * k);
      ViewDetections l, r;
      l.targets = {test::projected_detection(rig, 0, 4, T)};
      r.targets = {test::projected_detection(rig, 1, 4, T)};
      const FramePoses a =
          Locator(with_sigma, Catalog::thesis_default()).locate(l, r);
      const FramePoses b =
          Locator(bare, Catalog::thesis_default()).locate(l, r);
      // A calibration this poor may put a target past the locator's 3 mm
      // model check: counted, and the ratios taken over those located.
      ASSERT_EQ(a.targets.size(), b.targets.size());
      if (a.targets.empty()) {
        ++not_located;
        continue;
      }
      ASSERT_TRUE(a.targets[0].covariance && b.targets[0].covariance);
      const auto &Ca = *a.targets[0].covariance, &Cb = *b.targets[0].covariance;
      // Only the position block grows, by a third of sigma^2 per axis.
      const double s = cal.report.predicted_median_mm;
      Eigen::Matrix<double, 6, 6> added = Eigen::Matrix<double, 6, 6>::Zero();
      added.topLeftCorner<3, 3>().diagonal().setConstant(s * s / 3);
      EXPECT_LT((Ca - Cb - added).cwiseAbs().maxCoeff(), 1e-12);
      err2 += (a.targets[0].position_mm() - T.translation()).squaredNorm();
      var_with += Ca.topLeftCorner<3, 3>().trace();
      var_without += Cb.topLeftCorner<3, 3>().trace();
      ++n;
    }
  }
  const double ratio_with = std::sqrt(err2 / var_with);
  const double ratio_without = std::sqrt(err2 / var_without);
  std::printf("[ figures  ] %d calibrations (60 points, 0.5 px), %d poses: "
              "predicted calibration sigma %.4f mm; RMS error %.4f mm; "
              "error / predicted sigma %.2f with it, %.0f from the residuals "
              "alone; %d not located\n",
              calibrations, n, sigma_sum / calibrations, std::sqrt(err2 / n),
              ratio_with, ratio_without, not_located);
  EXPECT_LE(not_located, 6); // one calibration's targets at most
  EXPECT_GT(ratio_with, 0.5);
  EXPECT_LT(ratio_with, 2.0);
  EXPECT_GT(ratio_without, 2.0);
}

// The sigma survives the file, and a wrong one is refused by name.
TEST(PoseCovariance, CalibrationSigmaIsKeptInTheFile) {
  const std::string dir =
      (std::filesystem::temp_directory_path() /
       ("poscom-calibration-sigma-" + std::to_string(getpid())))
          .string();
  std::filesystem::create_directories(dir);
  PinholeStereoModel m(test::make_rig());
  m.set_calibration_sigma_mm(0.25);
  for (const char *ext : {".yml", ".json"}) {
    const std::string path = dir + "/calib" + ext;
    save_stereo_calibration(m, path);
    EXPECT_DOUBLE_EQ(load_stereo_calibration(path)->calibration_sigma_mm(),
                     0.25)
        << ext;
  }
  // Files without it (older ones, other tools') read as 0: not known.
  save_stereo_calibration(PinholeStereoModel(test::make_rig()),
                          dir + "/plain.yml");
  EXPECT_EQ(load_stereo_calibration(dir + "/plain.yml")->calibration_sigma_mm(),
            0.0);
  std::ifstream in(dir + "/calib.yml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const size_t at = text.find("calibration_sigma_mm: ");
  ASSERT_NE(at, std::string::npos);
  text = text.substr(0, at) + "calibration_sigma_mm: -1.\n";
  std::ofstream(dir + "/bad.yml") << text;
  try {
    load_stereo_calibration(dir + "/bad.yml");
    ADD_FAILURE() << "a negative sigma was accepted";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("calibration_sigma_mm"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}
