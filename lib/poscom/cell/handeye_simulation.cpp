#include "poscom/cell/handeye_simulation.h"

#include "poscom/cell/rig_noise.h"
#include "poscom/cell/rotation.h"

#include "poscom/core/error.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/pinhole_model.h"
#include "poscom/stereo/pose_fit.h"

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
  const double c_min = std::cos(o.tilt_min_deg * kDeg);
  const double cone = c_min - std::cos(o.tilt_max_deg * kDeg);
  const double tilt = std::acos(c_min - u01(rng) * cone);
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

// The default cell's two cameras as their true pinhole calibration.
std::shared_ptr<const StereoModel> default_rig() {
  const Scene cell = make_default_cell();
  PinholeStereo p;
  p.left = cell.cameras[0].intrinsics;
  p.right = cell.cameras[1].intrinsics;
  const Eigen::Isometry3d T = right_from_left(cell);
  p.R = T.linear();
  p.T = T.translation();
  return std::make_shared<PinholeStereoModel>(p, "default cell rig");
}

// The other labelling of a measured station: the pose times H, its points
// turned with it so that each pixel still shows the same point.
void turn_half(Station &s) {
  const Eigen::Isometry3d H = half_turn_z();
  s.T_rig_target = s.T_rig_target * H;
  for (auto &p : s.views.points_target)
    p = H * p; // H is its own inverse
}

} // namespace

std::optional<Station> measure_in_rig(const StereoModel &rig,
                                      const Eigen::Isometry3d &M,
                                      double sigma_px, std::mt19937 &rng) {
  std::normal_distribution<double> n(0, sigma_px / std::sqrt(2.0));
  const auto v = TargetGeometry{}.vertices_mm();
  Station s;
  s.views.points_target.assign(v.begin(), v.end());
  std::vector<Eigen::Vector3d> triangulated;
  for (const auto &p : v) {
    for (int view = 0; view < 2; ++view) {
      auto px = rig.project(view, M * p);
      if (!px || px->x() < 5 || px->y() < 5 ||
          px->x() > rig.image_width() - 6 || px->y() > rig.image_height() - 6)
        return std::nullopt;
      const double dx = n(rng), dy = n(rng);
      (view ? s.views.px_right : s.views.px_left)
          .push_back(*px + Eigen::Vector2d(dx, dy));
    }
    const auto t =
        rig.triangulate(s.views.px_left.back(), s.views.px_right.back());
    if (!t)
      return std::nullopt;
    triangulated.push_back(t->point_mm);
  }
  auto T = fit_rigid(s.views.points_target, triangulated);
  if (!T || !refine_pose_reprojection(rig, s.views.points_target,
                                      s.views.px_left, s.views.px_right, *T))
    return std::nullopt;
  s.T_rig_target = *T;
  s.rig_covariance = pose_covariance(rig, s.views.points_target,
                                     s.views.px_left, s.views.px_right, *T);
  if (!s.rig_covariance)
    return std::nullopt;
  return s;
}

HandEyeSim simulate_handeye(const HandEyeSimOptions &o) {
  std::mt19937 rng(o.seed);
  // The inverse kinematics draws its own numbers, so that the stations do
  // not depend on how many restarts it needed.
  std::mt19937 ik_rng(o.seed ^ 0x9e3779b9u);
  const RobotArm arm = RobotArm::ur5();
  HandEyeSim sim;
  cell_geometry(o.setup, sim.X_true, sim.Y_true);
  if (o.vertex_sigma_px > 0)
    sim.rig = default_rig();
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
    const Eigen::Isometry3d M_true = predict_rig_target(o.setup, A, X, Y);
    // Draws in the order of the pose-noise simulation's first version, so
    // that its seeded figures stay.
    Eigen::Isometry3d T_base_flange =
        noisy(A, o.robot_sigma_mm, o.robot_sigma_deg, false, rng);
    if (sim.outlier[i])
      T_base_flange.translation() += o.outlier_mm * draw3(n, rng).normalized();
    Station s;
    if (sim.rig) {
      auto m = measure_in_rig(*sim.rig, M_true, o.vertex_sigma_px, rng);
      if (!m)
        continue;
      s = std::move(*m);
    } else {
      s.T_rig_target = noisy(M_true, 0, o.target_sigma_deg, true, rng);
      const Eigen::Matrix3d C =
          rig_position_covariance(s.T_rig_target.translation(),
                                  o.target_sigma_mm, o.target_depth_ratio);
      s.T_rig_target.translation() +=
          Eigen::LLT<Eigen::Matrix3d>(C).matrixL() * draw3(n, rng);
    }
    s.label = "frame " + std::to_string(i);
    s.frame = long(i);
    s.T_base_flange = T_base_flange;
    if (sim.half_turn[i])
      turn_half(s);
    sim.stations.push_back(s);
    sim.T_rig_target_true.push_back(M_true);
    sim.joints.push_back(*q);
  }
  // Fixtures from their own numbers: the stations stay as they were.
  std::mt19937 fixture_rng(o.seed ^ 0x5bd1e995u);
  for (int tries = 0; sim.rig && int(sim.fixtures.size()) < o.fixture_targets;
       ++tries) {
    if (tries > 100 * o.fixture_targets)
      throw Error("simulate_handeye: no fixture fits in the rig's view");
    const Eigen::Isometry3d M = sample_rig_target(o, fixture_rng);
    auto m = measure_in_rig(*sim.rig, M, o.vertex_sigma_px, fixture_rng);
    if (!m)
      continue;
    m->label = "fixture " + std::to_string(sim.fixtures.size());
    sim.fixtures.push_back(std::move(*m));
    sim.fixtures_rig_true.push_back(M);
  }
  return sim;
}

} // namespace poscom
