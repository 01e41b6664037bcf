#include "poscom/cell/handeye_simulation.h"

#include "poscom/cell/rig_noise.h"
#include "poscom/cell/rotation.h"

#include "poscom/core/error.h"
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace poscom {

namespace {

constexpr double kDeg = M_PI / 180;

Eigen::Isometry3d make(const Eigen::Vector3d &t, const Eigen::Vector3d &w) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_exp(w);
  T.translation() = t;
  return T;
}

// Three draws in a fixed order (function arguments have none).
template <class D> Eigen::Vector3d draw3(D &d, std::mt19937 &rng) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k)
    v[k] = d(rng);
  return v;
}

// Rotation whose z axis is `z` (unit).
Eigen::Matrix3d frame_with_z(const Eigen::Vector3d &z) {
  const Eigen::Vector3d h = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                  : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = (h - h.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return R;
}

// True T_rig_target of one station: in a box around the view axis, facing
// the rig, tilted and yawed.
Eigen::Isometry3d sample_rig_target(const HandEyeSimOptions &o,
                                    std::mt19937 &rng) {
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d box = draw3(u, rng);
  const double yaw = M_PI * u(rng);
  if (o.single_axis) {
    T.translation() = Eigen::Vector3d(o.lateral_x_mm * box.x(),
                                      o.lateral_y_mm * box.y(), o.distance_mm);
    T.linear() = frame_with_z({0, 0, -1}) * rotation_exp({0, 0, yaw});
    return T;
  }
  T.translation() =
      Eigen::Vector3d(o.lateral_x_mm * box.x(), o.lateral_y_mm * box.y(),
                      o.distance_mm + o.depth_mm * box.z());
  const Eigen::Vector3d toward_rig = -T.translation().normalized();
  // Tilt angles uniform over the cone's area, axis at any in-plane angle.
  const double cone = 1 - std::cos(o.tilt_max_deg * kDeg);
  const double tilt = std::acos(1 - u01(rng) * cone);
  const double az = M_PI * u(rng);
  const Eigen::Matrix3d F = frame_with_z(toward_rig);
  const Eigen::Vector3d axis =
      F * Eigen::Vector3d(std::cos(az), std::sin(az), 0);
  T.linear() = rotation_exp(tilt * axis) * F * rotation_exp({0, 0, yaw});
  return T;
}

// The fixed parts of the cell: X on the flange, Y in the base.
void cell_geometry(HandEyeSetup s, Eigen::Isometry3d &X, Eigen::Isometry3d &Y) {
  if (s == HandEyeSetup::EyeToHand) {
    // Target 95 mm out from the flange, slightly off-centre and rotated;
    // the rig 1.45 m in front of the robot, looking back at it.
    X = make({12, -8, 95}, {0.04, -0.03, 0.6});
    Y.linear() = frame_with_z(Eigen::Vector3d(0, 1, -0.12).normalized());
    Y.translation() = Eigen::Vector3d(30, -1420, 420);
  } else {
    // Rig 50 mm below the flange looking along flange z; target on a table
    // 650 mm below the robot base, face up.
    X = make({60, -40, 50}, {0.03, 0.02, 1.2});
    Y = make({20, -350, -650}, {0.02, -0.01, 0.3});
  }
}

Eigen::Isometry3d noisy(const Eigen::Isometry3d &T, double sigma_mm,
                        double sigma_deg, bool left, std::mt19937 &rng) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Vector3d dt = draw3(n, rng);
  const Eigen::Vector3d dw = draw3(n, rng);
  const double per_axis = 1 / std::sqrt(3.0);
  Eigen::Isometry3d r = T;
  r.translation() += sigma_mm * per_axis * dt;
  const Eigen::Matrix3d D = rotation_exp(sigma_deg * per_axis * kDeg * dw);
  r.linear() =
      left ? Eigen::Matrix3d(D * T.linear()) : Eigen::Matrix3d(T.linear() * D);
  return r;
}

std::vector<bool> pick(int count, int n, std::mt19937 &rng) {
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), rng);
  std::vector<bool> r(n, false);
  for (int k = 0; k < std::min(count, n); ++k)
    r[idx[k]] = true;
  return r;
}

} // namespace

HandEyeSim simulate_handeye(const HandEyeSimOptions &o) {
  std::mt19937 rng(o.seed);
  // The inverse kinematics draws its own numbers, so that the stations do
  // not depend on how many restarts it needed.
  std::mt19937 ik_rng(o.seed ^ 0x9e3779b9u);
  const RobotArm arm = RobotArm::ur5();
  HandEyeSim sim;
  cell_geometry(o.setup, sim.X_true, sim.Y_true);
  sim.half_turn = pick(o.half_turn_stations, o.stations, rng);
  sim.outlier = pick(o.outlier_stations, o.stations, rng);
  std::normal_distribution<double> n(0, 1);
  int tries = 0;
  while (int(sim.stations.size()) < o.stations) {
    if (++tries > 100 * o.stations)
      throw Error("simulate_handeye: the arm cannot reach the stations");
    const Eigen::Isometry3d M = sample_rig_target(o, rng);
    const Eigen::Isometry3d &X = sim.X_true, &Y = sim.Y_true;
    const Eigen::Isometry3d A_want = o.setup == HandEyeSetup::EyeToHand
                                         ? Y * M * X.inverse()
                                         : Y * M.inverse() * X.inverse();
    // From the last station's joints first: neighbours are reached fast.
    const auto q = arm.inverse(
        A_want, ik_rng, 8, sim.joints.empty() ? nullptr : &sim.joints.back());
    if (!q)
      continue;
    const size_t i = sim.stations.size();
    const Eigen::Isometry3d A = arm.forward(*q);
    Station s;
    s.label = "frame " + std::to_string(i);
    s.T_base_flange = noisy(A, o.robot_sigma_mm, o.robot_sigma_deg, false, rng);
    if (sim.outlier[i])
      s.T_base_flange.translation() +=
          o.outlier_mm * draw3(n, rng).normalized();
    s.T_rig_target = noisy(predict_rig_target(o.setup, A, X, Y), 0,
                           o.target_sigma_deg, true, rng);
    const Eigen::Matrix3d C = rig_position_covariance(
        s.T_rig_target.translation(), o.target_sigma_mm, o.target_depth_ratio);
    s.T_rig_target.translation() +=
        Eigen::LLT<Eigen::Matrix3d>(C).matrixL() * draw3(n, rng);
    if (sim.half_turn[i])
      s.T_rig_target = s.T_rig_target * half_turn_z();
    sim.stations.push_back(s);
    sim.joints.push_back(*q);
  }
  return sim;
}

} // namespace poscom
