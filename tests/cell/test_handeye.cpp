// Hand-eye and robot-world solves on the simulated UR5 cell
// (handeye_simulation.h): 20 stations, tilts up to 35 deg, any yaw, 1 m
// from the rig, robot noise 0.03 mm / 0.005 deg, rig noise 0.03 mm /
// 0.03 deg, 8 of 20 stations in the other half-turn labelling. Errors are
// rms over 20 seeds; the solver's own standard deviations predict them.
#include "handeye_fixture.h"

#include "poscom/cell/handeye_result.h"
#include "poscom/cell/handeye_simulation.h"
#include "poscom/cell/handeye_solver.h"
#include "poscom/cell/rotation.h"
#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

using namespace poscom;

namespace {

struct Figures {
  double rig_mm = 0, rig_deg = 0, target_mm = 0, target_deg = 0;
  double rig_mm_median = 0;
  double rig_sigma_mm = 0;     ///< rms of the solver's predicted sigma norms
  double fixture_worst_mm = 0; ///< eye-to-hand fixtures in the base
  int wrong_flags = 0, wrong_half_turns = 0;
};

using test::angle_deg;

Figures run(HandEyeSetup setup, int outliers, int seeds = 20,
            test::RigMode mode = test::RigMode::PoseNoise) {
  Figures f;
  std::vector<double> rig;
  for (int k = 0; k < seeds; ++k) {
    const test::HandEyeTrial t = test::handeye_trial(setup, outliers, k, mode);
    const HandEyeSim &sim = t.sim;
    const HandEyeResult &r = t.result;
    const bool e2h = setup == HandEyeSetup::EyeToHand;
    // The rig's transform: base<-rig (eye-to-hand) or flange<-rig.
    const auto &rig_est = e2h ? r.Y : r.X,
               &rig_true = e2h ? sim.Y_true : sim.X_true;
    const auto &tg_est = e2h ? r.X : r.Y,
               &tg_true = e2h ? sim.X_true : sim.Y_true;
    const double e = (rig_est.translation() - rig_true.translation()).norm();
    rig.push_back(e);
    f.rig_mm += e * e;
    f.rig_deg += std::pow(angle_deg(rig_est.linear(), rig_true.linear()), 2);
    f.target_mm += (tg_est.translation() - tg_true.translation()).squaredNorm();
    f.target_deg += std::pow(angle_deg(tg_est.linear(), tg_true.linear()), 2);
    f.rig_sigma_mm += (e2h ? r.Y_sigma_mm : r.X_sigma_mm).squaredNorm();
    if (e2h)
      for (double e : test::fixture_errors_mm(t))
        f.fixture_worst_mm = std::max(f.fixture_worst_mm, e);
    for (size_t i = 0; i < sim.stations.size(); ++i) {
      f.wrong_flags += r.stations[i].used == sim.outlier[i];
      f.wrong_half_turns += r.stations[i].half_turn != sim.half_turn[i];
    }
  }
  for (double *v :
       {&f.rig_mm, &f.rig_deg, &f.target_mm, &f.target_deg, &f.rig_sigma_mm})
    *v = std::sqrt(*v / seeds);
  std::nth_element(rig.begin(), rig.begin() + seeds / 2, rig.end());
  f.rig_mm_median = rig[seeds / 2];
  std::printf("rig %.4f mm (median %.4f, predicted %.4f) %.5f deg, target "
              "%.4f mm %.5f deg; wrong flags %d, wrong half turns %d\n",
              f.rig_mm, f.rig_mm_median, f.rig_sigma_mm, f.rig_deg, f.target_mm,
              f.target_deg, f.wrong_flags, f.wrong_half_turns);
  return f;
}

} // namespace

// Measured: base<-rig 0.040 mm rms (median 0.039) / 0.0025 deg, flange<-
// target 0.014 mm; the predicted sigma is 0.040 mm, so these stations allow
// no better (the rig's rotation error times its 1 m lever arm dominates).
TEST(HandEye, EyeToHandAccuracy) {
  const Figures f = run(HandEyeSetup::EyeToHand, 0);
  EXPECT_LE(f.rig_mm, 0.05);
  EXPECT_LE(f.rig_deg, 0.008);
  EXPECT_LE(f.target_mm, 0.05);
  EXPECT_NEAR(f.rig_mm / f.rig_sigma_mm, 1.0, 0.3);
  EXPECT_EQ(f.wrong_half_turns, 0);
  EXPECT_LE(f.wrong_flags, 2); // chi-square p = 0.001 over 400 stations
}

// Measured: flange<-rig 0.055 mm rms / 0.0039 deg, base<-target 0.034 mm.
// The rig's translation misses 0.04 mm: the robot's 0.005 deg at the 1 m
// between the rig and the target alone is 0.05 mm per station.
TEST(HandEye, EyeInHandAccuracy) {
  const Figures f = run(HandEyeSetup::EyeInHand, 0);
  EXPECT_LE(f.rig_mm, 0.075);
  EXPECT_LE(f.rig_deg, 0.008);
  EXPECT_LE(f.target_mm, 0.05);
  EXPECT_NEAR(f.rig_mm / f.rig_sigma_mm, 1.0, 0.3);
  EXPECT_EQ(f.wrong_half_turns, 0);
  EXPECT_LE(f.wrong_flags, 2);
}

// Three stations with the robot 5 mm off: exactly those flagged, the
// figures as with 17 good stations (measured base<-rig 0.050 mm, predicted
// 0.042; flange<-rig 0.060 mm eye-in-hand).
TEST(HandEye, OutlierStationsFlagged) {
  const Figures a = run(HandEyeSetup::EyeToHand, 3);
  EXPECT_EQ(a.wrong_flags, 0);
  EXPECT_LE(a.rig_mm, 0.055);
  EXPECT_LE(a.rig_deg, 0.008);
  EXPECT_LE(a.target_mm, 0.05);
  const Figures b = run(HandEyeSetup::EyeInHand, 3);
  EXPECT_EQ(b.wrong_flags, 0);
  EXPECT_LE(b.rig_mm, 0.075);
  EXPECT_LE(b.rig_deg, 0.008);
  EXPECT_LE(b.target_mm, 0.05);
}

// The rig measures the target's vertices (0.03 px, as the detector on
// the default cell) and the solve uses their reprojection. Measured over
// these 20 seeds: base<-rig 0.036 mm / 0.0020 deg, flange<-target 0.013 mm
// (100 seeds: 0.038 mm, 0.012 mm), fixtures in the base worst 0.094 mm;
// eye-in-hand flange<-rig 0.043 mm (100 seeds 0.054, predicted 0.056: the
// robot's 0.005 deg at the 1 m from the rig to the target is 0.087 mm a
// station), base<-target 0.028 mm.
TEST(HandEye, ReprojectionAccuracy) {
  const Figures a =
      run(HandEyeSetup::EyeToHand, 0, 20, test::RigMode::Reprojection);
  EXPECT_LE(a.rig_mm, 0.04);
  EXPECT_LE(a.rig_deg, 0.008);
  EXPECT_LE(a.target_mm, 0.05);
  EXPECT_NEAR(a.rig_mm / a.rig_sigma_mm, 1.0, 0.3);
  EXPECT_EQ(a.wrong_half_turns, 0);
  EXPECT_LE(a.wrong_flags, 2);
  // 100 fixtures located and moved into the base through the result.
  EXPECT_LE(a.fixture_worst_mm, 0.1);
  std::printf("fixtures in the base: worst %.4f mm\n", a.fixture_worst_mm);
  const Figures b =
      run(HandEyeSetup::EyeInHand, 0, 20, test::RigMode::Reprojection);
  EXPECT_LE(b.rig_mm, 0.06);
  EXPECT_LE(b.rig_deg, 0.008);
  EXPECT_LE(b.target_mm, 0.05);
  EXPECT_NEAR(b.rig_mm / b.rig_sigma_mm, 1.0, 0.3);
  EXPECT_EQ(b.wrong_half_turns, 0);
  EXPECT_LE(b.wrong_flags, 2);
}

// Three robot poses 5 mm off on measured vertices: flagged in both modes
// that use what the rig measured (pose covariance, reprojection).
TEST(HandEye, MeasuredOutliersFlagged) {
  for (auto mode : {test::RigMode::PoseCovariance, test::RigMode::Reprojection})
    for (auto setup : {HandEyeSetup::EyeToHand, HandEyeSetup::EyeInHand}) {
      const Figures f = run(setup, 3, 10, mode);
      EXPECT_LE(f.wrong_flags, 1) << int(mode) << " " << int(setup);
      EXPECT_EQ(f.wrong_half_turns, 0);
      EXPECT_LE(f.rig_mm, 0.075);
      EXPECT_LE(f.target_mm, 0.05);
    }
}

TEST(HandEye, MostStationsInTheOtherLabelling) {
  HandEyeSimOptions so;
  so.half_turn_stations = 13;
  const HandEyeSim sim = simulate_handeye(so);
  const HandEyeResult r = solve_handeye(sim.stations, HandEyeOptions{});
  // The result follows the majority: the target frame half-turned.
  const Eigen::Isometry3d X = sim.X_true * half_turn_z();
  EXPECT_LT((r.X.translation() - X.translation()).norm(), 0.05);
  EXPECT_LT(angle_deg(r.X.linear(), X.linear()), 0.03);
  for (size_t i = 0; i < sim.stations.size(); ++i)
    EXPECT_NE(r.stations[i].half_turn, sim.half_turn[i]) << i;
}

TEST(HandEye, OneAxisMotionRefused) {
  HandEyeSimOptions so;
  so.single_axis = true;
  const HandEyeSim sim = simulate_handeye(so);
  try {
    solve_handeye(sim.stations, HandEyeOptions{});
    FAIL() << "solved a one-axis motion";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("about one axis"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("perpendicular"), std::string::npos);
  }
}

TEST(HandEye, TooFewStationsRefused) {
  HandEyeSimOptions so;
  so.stations = 3;
  const HandEyeSim sim = simulate_handeye(so);
  try {
    solve_handeye(sim.stations, HandEyeOptions{});
    FAIL() << "solved from 3 stations";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("too few stations"), std::string::npos)
        << e.what();
  }
}

TEST(HandEye, NoRotationRefused) {
  HandEyeSimOptions so;
  const HandEyeSim sim = simulate_handeye(so);
  std::vector<Station> st = sim.stations;
  for (auto &s : st) { // translations only
    s.T_base_flange.linear() = st[0].T_base_flange.linear();
    s.T_rig_target.linear() = st[0].T_rig_target.linear();
  }
  try {
    solve_handeye(st, HandEyeOptions{});
    FAIL() << "solved without rotation";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("hardly rotates"), std::string::npos)
        << e.what();
  }
}

TEST(HandEye, WrongSetupFlagsTooManyAndFails) {
  HandEyeSimOptions so;
  so.setup = HandEyeSetup::EyeInHand;
  const HandEyeSim sim = simulate_handeye(so);
  HandEyeOptions o; // eye-to-hand on eye-in-hand data
  try {
    solve_handeye(sim.stations, o);
    FAIL() << "solved with the wrong set-up";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("check --setup"), std::string::npos)
        << e.what();
  }
}

TEST(HandEye, NonFiniteStationRefused) {
  HandEyeSim sim = simulate_handeye(HandEyeSimOptions{});
  sim.stations[4].T_rig_target.translation().x() = NAN;
  EXPECT_THROW(solve_handeye(sim.stations, HandEyeOptions{}), Error);
}

TEST(RobotArm, InverseReachesTheForward) {
  const RobotArm arm = RobotArm::ur5();
  std::mt19937 rng(3);
  JointAngles q;
  q << 0.3, -1.2, 1.4, -0.9, 1.1, 0.5;
  const Eigen::Isometry3d T = arm.forward(q);
  // UR5 home pose: all zero, flange at x = -817.25, y = -191.45.
  const Eigen::Isometry3d H = arm.forward(JointAngles::Zero());
  EXPECT_NEAR(H.translation().x(), -817.25, 1e-9);
  EXPECT_NEAR(H.translation().y(), -191.45, 1e-9);
  const auto r = arm.inverse(T, rng);
  ASSERT_TRUE(r);
  EXPECT_LT((arm.forward(*r).translation() - T.translation()).norm(), 1e-5);
  // Out of reach: 2 m away.
  Eigen::Isometry3d far = T;
  far.translation() = Eigen::Vector3d(2000, 0, 0);
  EXPECT_FALSE(arm.inverse(far, rng, 2));
}

TEST(HandEye, PosesInBase) {
  HandEyeCalibration c;
  c.Y = Eigen::Translation3d(10, 20, 30) *
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  LocatorOptions lo;
  locate_in_base(lo, c, "result.json");
  EXPECT_EQ(lo.reference, "left-camera"); // located in the result's frame
  EXPECT_EQ(lo.output_frame, "base");
  // What the locator then does with them (LocatorOptions::output_frame).
  FramePoses p;
  TargetPose t;
  t.id = 3;
  t.T_ref_target.translation() = Eigen::Vector3d(1, 0, 1000);
  t.vertices_mm[0] = Eigen::Vector3d(1, 0, 1000);
  p.targets.push_back(t);
  FramePoses b = p;
  move_frame_poses(b, lo.T_output_reference, lo.output_frame);
  EXPECT_EQ(b.reference, "base");
  EXPECT_LT((b.targets[0].position_mm() - Eigen::Vector3d(10, 21, 1030)).norm(),
            1e-12);
  EXPECT_LT(
      (b.targets[0].vertices_mm[0] - Eigen::Vector3d(10, 21, 1030)).norm(),
      1e-12);
  EXPECT_NEAR(b.targets[0].angle_deg, 90, 1e-9); // target x now along base y
  c.setup = HandEyeSetup::EyeInHand;
  EXPECT_THROW(locate_in_base(lo, c, "result.json"), Error);
}
