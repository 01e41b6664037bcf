// Bench: the project's hand-eye solve against OpenCV's seven methods
// (calibrateHandEye: Tsai, Park, Horaud, Andreff, Daniilidis;
// calibrateRobotWorldHandEye: Shah, Li) on the same simulated stations.
// OpenCV gets the poses with the half turn already made consistent (from
// the simulation's truth), ours gets them as the rig reports them. For the
// hand-eye methods the second transform is the average of the stations'
// A_i X B_i^-1, as users do. Prints rms errors over the trials and the best
// OpenCV figure as a multiple of ours. Today (20 trials, eye-to-hand):
// base<-rig 3.0x (0.040 vs Shah 0.120 mm) and 3.6x in rotation, flange<-
// target 6.7x in position but 1.43x in rotation: that rotation comes from
// the rig's orientation noise alone (positions do not see it), where OpenCV
// is near the bound too.
//   bench_handeye [TRIALS]   (default 20)
#include "handeye_fixture.h"

#include "poscom/cell/closed_form.h"
#include "poscom/cell/handeye_simulation.h"
#include "poscom/cell/handeye_solver.h"
#include "poscom/cell/rotation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>
#include <vector>

using namespace poscom;

namespace {

using test::angle_deg;

struct Errors {
  double x_mm = 0, x_deg = 0, y_mm = 0, y_deg = 0;
};

Errors errors(const HandEyeSim &sim, const Eigen::Isometry3d &X,
              const Eigen::Isometry3d &Y) {
  return {(X.translation() - sim.X_true.translation()).norm(),
          angle_deg(X.linear(), sim.X_true.linear()),
          (Y.translation() - sim.Y_true.translation()).norm(),
          angle_deg(Y.linear(), sim.Y_true.linear())};
}

void split(const Eigen::Isometry3d &T, std::vector<cv::Mat> &R,
           std::vector<cv::Mat> &t) {
  cv::Mat r, v;
  cv::eigen2cv(Eigen::Matrix3d(T.linear()), r);
  cv::eigen2cv(Eigen::Vector3d(T.translation()), v);
  R.push_back(r);
  t.push_back(v);
}

Eigen::Isometry3d join(const cv::Mat &R, const cv::Mat &t) {
  Eigen::Matrix3d r;
  Eigen::Vector3d v;
  cv::cv2eigen(R, r);
  cv::cv2eigen(t, v);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation(r);
  T.translation() = v;
  return T;
}

// OpenCV's seven results (X, Y) on stations A_i, M_i (consistent labels).
std::map<std::string, std::pair<Eigen::Isometry3d, Eigen::Isometry3d>>
opencv_results(HandEyeSetup setup, const std::vector<Eigen::Isometry3d> &A,
               const std::vector<Eigen::Isometry3d> &M) {
  std::map<std::string, std::pair<Eigen::Isometry3d, Eigen::Isometry3d>> out;
  const bool e2h = setup == HandEyeSetup::EyeToHand;
  std::vector<Eigen::Isometry3d> B;
  for (const auto &m : M)
    B.push_back(b_of(setup, m));
  std::vector<cv::Mat> Rg, tg, Rc, tc;
  for (size_t i = 0; i < A.size(); ++i) {
    split(e2h ? A[i].inverse() : A[i], Rg, tg);
    split(M[i], Rc, tc);
  }
  const std::pair<const char *, cv::HandEyeCalibrationMethod> he[] = {
      {"Tsai", cv::CALIB_HAND_EYE_TSAI},
      {"Park", cv::CALIB_HAND_EYE_PARK},
      {"Horaud", cv::CALIB_HAND_EYE_HORAUD},
      {"Andreff", cv::CALIB_HAND_EYE_ANDREFF},
      {"Daniilidis", cv::CALIB_HAND_EYE_DANIILIDIS}};
  for (const auto &[name, m] : he) {
    cv::Mat R, t;
    cv::calibrateHandEye(Rg, tg, Rc, tc, R, t, m);
    const Eigen::Isometry3d S = join(R, t);
    if (e2h) { // S = T_base_rig = Y; X = mean of A^-1 Y M
      std::vector<Eigen::Isometry3d> Ai, Mi;
      for (size_t i = 0; i < A.size(); ++i) {
        Ai.push_back(A[i].inverse());
        Mi.push_back(M[i].inverse());
      }
      out[name] = {average_y(Ai, Mi, S), S};
    } else { // S = T_flange_rig = X; Y = mean of A X M
      out[name] = {S, average_y(A, B, S)};
    }
  }
  // T_c_w = T_c_g T_g_b T_b_w: eye-in-hand c = rig, w = target;
  // eye-to-hand c = target, w = rig.
  std::vector<cv::Mat> Rw, tw, Rb, tb;
  for (size_t i = 0; i < A.size(); ++i) {
    split(e2h ? M[i].inverse() : M[i], Rw, tw);
    split(A[i].inverse(), Rb, tb);
  }
  const std::pair<const char *, cv::RobotWorldHandEyeCalibrationMethod> rw[] = {
      {"Shah", cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH},
      {"Li", cv::CALIB_ROBOT_WORLD_HAND_EYE_LI}};
  for (const auto &[name, m] : rw) {
    cv::Mat Rbw, tbw, Rgc, tgc;
    cv::calibrateRobotWorldHandEye(Rw, tw, Rb, tb, Rbw, tbw, Rgc, tgc, m);
    out[name] = {join(Rgc, tgc).inverse(), join(Rbw, tbw).inverse()};
  }
  return out;
}

const char *mode_name(test::RigMode m) {
  switch (m) {
  case test::RigMode::PoseNoise:
    return "rig pose noise 0.03 mm / 0.03 deg, solved on poses";
  case test::RigMode::PoseSigmas:
    return "rig measures vertices, solved on poses with the sigma options";
  case test::RigMode::PoseCovariance:
    return "rig measures vertices, solved on poses with their covariance";
  case test::RigMode::Reprojection:
    return "rig measures vertices, solved on their reprojection";
  }
  return "";
}

void bench(HandEyeSetup setup, int outliers, int trials, test::RigMode mode) {
  std::map<std::string, Errors> sum;
  std::vector<std::string> order = {"poscom", "poscom closed form"};
  int flagged_right = 0, flagged_wrong = 0;
  Errors predicted; // the solver's own standard deviations (norms), squared
  double rig_mm2 = 0, rig_deg2 = 0; // the rig's own pose errors, squared
  int rig_n = 0;
  double fixture2 = 0, fixture_worst = 0; // fixtures in the base (mm)
  int fixture_n = 0;

  for (int k = 0; k < trials; ++k) {
    const test::HandEyeTrial t = test::handeye_trial(setup, outliers, k, mode);
    const HandEyeSim &sim = t.sim;
    const HandEyeResult &r = t.result;
    for (size_t i = 0; i < sim.stations.size(); ++i) {
      const Eigen::Isometry3d M =
          sim.half_turn[i] ? sim.stations[i].T_rig_target * half_turn_z()
                           : sim.stations[i].T_rig_target;
      const Eigen::Isometry3d &T = sim.T_rig_target_true[i];
      rig_mm2 += (M.translation() - T.translation()).squaredNorm();
      rig_deg2 += std::pow(angle_deg(M.linear(), T.linear()), 2);
      ++rig_n;
    }
    if (setup == HandEyeSetup::EyeToHand)
      for (double e : test::fixture_errors_mm(t)) {
        fixture2 += e * e;
        fixture_worst = std::max(fixture_worst, e);
        ++fixture_n;
      }
    predicted.x_mm += r.X_sigma_mm.squaredNorm();
    predicted.x_deg += r.X_sigma_deg.squaredNorm();
    predicted.y_mm += r.Y_sigma_mm.squaredNorm();
    predicted.y_deg += r.Y_sigma_deg.squaredNorm();
    for (size_t i = 0; i < sim.stations.size(); ++i)
      (r.stations[i].used == !sim.outlier[i] ? flagged_right : flagged_wrong) +=
          1;
    std::vector<std::pair<std::string, Errors>> all = {
        {"poscom", errors(sim, r.X, r.Y)},
        {"poscom closed form", errors(sim, r.X_closed_form, r.Y_closed_form)}};
    std::vector<Eigen::Isometry3d> A, M;
    for (size_t i = 0; i < sim.stations.size(); ++i) {
      A.push_back(sim.stations[i].T_base_flange);
      M.push_back(sim.half_turn[i]
                      ? sim.stations[i].T_rig_target * half_turn_z()
                      : sim.stations[i].T_rig_target);
    }
    for (const auto &[name, xy] : opencv_results(setup, A, M)) {
      all.push_back({"OpenCV " + name, errors(sim, xy.first, xy.second)});
      if (k == 0)
        order.push_back("OpenCV " + name);
    }
    for (const auto &[name, e] : all) {
      Errors &s = sum[name];
      s.x_mm += e.x_mm * e.x_mm;
      s.x_deg += e.x_deg * e.x_deg;
      s.y_mm += e.y_mm * e.y_mm;
      s.y_deg += e.y_deg * e.y_deg;
    }
  }
  const bool e2h = setup == HandEyeSetup::EyeToHand;
  std::printf("\n%s, %d stations, %d with the robot %.0f mm off, %d trials "
              "(rms errors)\n%s; the rig's poses %.4f mm %.4f deg rms\n",
              handeye_setup_name(setup), 20, outliers, 5.0, trials,
              mode_name(mode), std::sqrt(rig_mm2 / rig_n),
              std::sqrt(rig_deg2 / rig_n));
  std::printf("%-22s %12s %12s %12s %12s\n", "method",
              e2h ? "rig mm" : "rig mm", "rig deg",
              e2h ? "target mm" : "target mm", "target deg");
  sum["poscom predicted sigma"] = predicted;
  order.insert(order.begin() + 1, "poscom predicted sigma");
  for (const auto &name : order) {
    const Errors &s = sum[name];
    // rig = base<-rig (eye-to-hand, Y) or flange<-rig (eye-in-hand, X).
    const double rig_mm = std::sqrt((e2h ? s.y_mm : s.x_mm) / trials);
    const double rig_deg = std::sqrt((e2h ? s.y_deg : s.x_deg) / trials);
    const double tg_mm = std::sqrt((e2h ? s.x_mm : s.y_mm) / trials);
    const double tg_deg = std::sqrt((e2h ? s.x_deg : s.y_deg) / trials);
    std::printf("%-22s %12.4f %12.5f %12.4f %12.5f\n", name.c_str(), rig_mm,
                rig_deg, tg_mm, tg_deg);
  }
  // Best of OpenCV's seven per column, as a multiple of ours.
  double best[4] = {1e300, 1e300, 1e300, 1e300}, ours[4] = {};
  for (const auto &name : order) {
    const Errors &s = sum[name];
    const double v[4] = {e2h ? s.y_mm : s.x_mm, e2h ? s.y_deg : s.x_deg,
                         e2h ? s.x_mm : s.y_mm, e2h ? s.x_deg : s.y_deg};
    for (int c = 0; c < 4; ++c) {
      if (name == "poscom")
        ours[c] = std::sqrt(v[c] / trials);
      else if (name.rfind("OpenCV", 0) == 0)
        best[c] = std::min(best[c], std::sqrt(v[c] / trials));
    }
  }
  std::printf("%-22s %11.2fx %11.2fx %11.2fx %11.2fx\n", "best OpenCV / poscom",
              best[0] / ours[0], best[1] / ours[1], best[2] / ours[2],
              best[3] / ours[3]);
  std::printf("stations classified right %d, wrong %d\n", flagged_right,
              flagged_wrong);
  if (fixture_n)
    std::printf("%d fixtures through the result into the base: rms %.4f mm, "
                "worst %.4f mm\n",
                fixture_n, std::sqrt(fixture2 / fixture_n), fixture_worst);
}

} // namespace

// How the station plan moves the eye-in-hand rig's error, which the robot's
// orientation noise at the 1 m lever bounds: steeper tilts and more
// stations, on the reprojection solve.
void station_plans(int trials) {
  struct Plan {
    const char *name;
    int stations;
    double tilt_min_deg;
    double robot_deg = 0.005;
  };
  const Plan plans[] = {{"20 stations, tilt 0-35 deg", 20, 0},
                        {"20 stations, tilt 25-35 deg", 20, 25},
                        {"30 stations, tilt 0-35 deg", 30, 0},
                        {"30 stations, tilt 25-35 deg", 30, 25},
                        {"20, robot 0.0005 deg (not 0.005)", 20, 0, 0.0005}};
  std::printf("\neye-in-hand station plans, rig measures vertices, solved on "
              "their reprojection, %d trials (rms errors)\n",
              trials);
  std::printf("%-32s %12s %12s %12s %12s\n", "plan", "rig mm", "predicted",
              "rig deg", "target mm");
  for (const Plan &p : plans) {
    double mm = 0, sig = 0, deg = 0, tg = 0;
    for (int k = 0; k < trials; ++k) {
      HandEyeSimOptions so;
      so.setup = HandEyeSetup::EyeInHand;
      so.seed = 1000 + k;
      so.stations = p.stations;
      so.tilt_min_deg = p.tilt_min_deg;
      so.robot_sigma_deg = p.robot_deg;
      const test::HandEyeTrial t =
          test::handeye_trial(so, test::RigMode::Reprojection);
      const HandEyeResult &r = t.result;
      mm += (r.X.translation() - t.sim.X_true.translation()).squaredNorm();
      sig += r.X_sigma_mm.squaredNorm();
      deg += std::pow(angle_deg(r.X.linear(), t.sim.X_true.linear()), 2);
      tg += (r.Y.translation() - t.sim.Y_true.translation()).squaredNorm();
    }
    std::printf("%-32s %12.4f %12.4f %12.5f %12.4f\n", p.name,
                std::sqrt(mm / trials), std::sqrt(sig / trials),
                std::sqrt(deg / trials), std::sqrt(tg / trials));
  }
}

int main(int argc, char **argv) {
  const int trials = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  using test::RigMode;
  for (auto mode : {RigMode::PoseNoise, RigMode::PoseSigmas,
                    RigMode::PoseCovariance, RigMode::Reprojection})
    for (auto s : {HandEyeSetup::EyeToHand, HandEyeSetup::EyeInHand})
      for (int outliers : {0, 3})
        bench(s, outliers, trials, mode);
  station_plans(trials);
  return 0;
}
