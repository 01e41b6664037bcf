#include "poscom/cell/handeye_solver.h"

#include "poscom/cell/closed_form.h"
#include "poscom/cell/half_turn.h"
#include "poscom/cell/rig_noise.h"
#include "poscom/cell/rotation.h"
#include "poscom/core/error.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace poscom {

namespace {

constexpr double kDeg = M_PI / 180;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

struct Unknowns {
  Eigen::Isometry3d X, Y;
};

// Translation added in the parent frame, rotation as a right increment.
Eigen::Isometry3d moved(const Eigen::Isometry3d &T,
                        const Eigen::Ref<const Eigen::Vector3d> &dt,
                        const Eigen::Ref<const Eigen::Vector3d> &dw) {
  Eigen::Isometry3d r = T;
  r.translation() += dt;
  r.linear() = T.linear() * rotation_exp(dw);
  return r;
}

Unknowns moved(const Unknowns &u, const Vec12 &d) {
  return {moved(u.X, d.segment<3>(0), d.segment<3>(3)),
          moved(u.Y, d.segment<3>(6), d.segment<3>(9))};
}

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

// Per station: its labelling and the Cholesky factor of its error
// covariance, fixed during one LM run.
struct StationModel {
  bool flip = false;
  Eigen::LLT<MatX> llt;
};

// Measured minus predicted for station s with the robot at A: the pose
// error (6) in pose mode, the vertices' pixels (4n) in reprojection mode.
// The station's points are in its own labelling, the prediction in the
// solve's, so the prediction is turned by the station's half turn.
VecX raw_error(const HandEyeOptions &o, const Station &s, bool flip,
               const Eigen::Isometry3d &A, const Unknowns &u) {
  const Eigen::Isometry3d P = predict_rig_target(o.setup, A, u.X, u.Y);
  if (!o.rig.model)
    return pose_error(labelled(s, flip), P);
  const VecX m = measured_pixels(s.views);
  const auto px = station_pixels(o.rig, s.views, flip ? P * half_turn_z() : P);
  // A point behind a camera: a step too far, never taken.
  return px ? VecX(m - *px) : VecX(VecX::Constant(m.size(), 1e3));
}

// The rig's share of a station's error covariance.
MatX rig_covariance(const HandEyeOptions &o, const Station &s,
                    const Eigen::Isometry3d &A, const Unknowns &u) {
  if (o.rig.model) {
    const auto n = Eigen::Index(4 * s.views.points_target.size());
    return MatX::Identity(n, n) * (o.pixel_sigma_px * o.pixel_sigma_px);
  }
  if (o.use_pose_covariance && s.rig_covariance)
    return *s.rig_covariance;
  const double axis2 = 1.0 / 3; // magnitude -> per-axis variance
  Mat6 S = Mat6::Zero();
  S.topLeftCorner<3, 3>() = rig_position_covariance(
      predict_rig_target(o.setup, A, u.X, u.Y).translation(), o.target_sigma_mm,
      o.target_depth_ratio);
  S.diagonal().tail<3>().setConstant(std::pow(o.target_sigma_deg * kDeg, 2) *
                                     axis2);
  return S;
}

MatX station_covariance(const HandEyeOptions &o, const Station &s, bool flip,
                        const Unknowns &u) {
  const Eigen::Isometry3d &A = s.T_base_flange;
  const double axis2 = 1.0 / 3;
  // Robot noise carried to the error by a numerical Jacobian (the geometry
  // differs per station and set-up; 6 central differences).
  const double sm = o.robot_sigma_mm * std::sqrt(axis2);
  const double sr = o.robot_sigma_deg * kDeg * std::sqrt(axis2);
  const double sig[6] = {sm, sm, sm, sr, sr, sr};
  // Differences of predictions, not of errors: a pose error near a half
  // turn (the other labelling) would bend the rotation log's derivative.
  auto change = [&](const Eigen::Isometry3d &A1, const Eigen::Isometry3d &A2) {
    if (!o.rig.model)
      return VecX(pose_error(predict_rig_target(o.setup, A1, u.X, u.Y),
                             predict_rig_target(o.setup, A2, u.X, u.Y)));
    return VecX(raw_error(o, s, flip, A2, u) - raw_error(o, s, flip, A1, u));
  };
  MatX J(o.rig.model ? 4 * Eigen::Index(s.views.points_target.size()) : 6, 6);
  for (int k = 0; k < 6; ++k) {
    Vec6 d = Vec6::Zero();
    const double h = k < 3 ? 1e-3 : 1e-6;
    d[k] = h;
    const Eigen::Isometry3d p = moved(A, d.head<3>(), d.tail<3>());
    d[k] = -h;
    const Eigen::Isometry3d m = moved(A, d.head<3>(), d.tail<3>());
    J.col(k) = change(p, m) / (2 * h) * sig[k];
  }
  return rig_covariance(o, s, A, u) + J * J.transpose();
}

VecX whitened(const HandEyeOptions &o, const Station &s, const StationModel &m,
              const Unknowns &u) {
  return m.llt.matrixL().solve(raw_error(o, s, m.flip, s.T_base_flange, u));
}

// Chi-square quantiles by Wilson-Hilferty (within 1 % for 6 dof and up):
// the median, and the quantile of the same tail as `chi2_6` has for 6 dof.
double chi2_median(double dof) { return dof * std::pow(1 - 2 / (9 * dof), 3); }
double chi2_same_tail(double chi2_6, double dof) {
  const double s6 = std::sqrt(2.0 / 54);
  const double z = (std::cbrt(chi2_6 / 6) - (1 - 2.0 / 54)) / s6;
  const double s = std::sqrt(2 / (9 * dof));
  return dof * std::pow(1 - 2 / (9 * dof) + z * s, 3);
}

// The Huber threshold for a station's whitened error of `dof` numbers:
// huber_k is stated for a pose's 6, whose norm is about sqrt(6); a 32-pixel
// error's is about sqrt(32), and the same k would put every station on the
// linear branch.
double huber_k_for(const HandEyeOptions &o, Eigen::Index dof) {
  return o.huber_k * std::sqrt(double(dof) / 6);
}

double huber(double r, double k) {
  return r <= k ? 0.5 * r * r : k * r - 0.5 * k * k;
}

struct Problem {
  const std::vector<Station> &st;
  HandEyeOptions o; // pixel_sigma_px filled in reprojection mode
  std::vector<StationModel> model;
  std::vector<bool> used;

  // Labelling and covariance per station at the estimate u: the labelling
  // is the one closer to the prediction, so the solve itself keeps every
  // station consistent with the others.
  void update_models(const Unknowns &u) {
    for (size_t i = 0; i < st.size(); ++i) {
      double c[2];
      Eigen::LLT<MatX> llt[2];
      for (int f = 0; f < 2; ++f) {
        model[i].flip = f == 1;
        // The covariance depends on the labelling only in reprojection
        // mode (the points move with it).
        if (f == 1 && !o.rig.model)
          llt[1] = llt[0];
        else
          llt[f].compute(station_covariance(o, st[i], f == 1, u));
        if (llt[f].info() != Eigen::Success)
          throw Error("hand-eye: " + st[i].label +
                      ": its error covariance is not positive definite (a "
                      "pose line's covariance of zeros, or a pixel noise of "
                      "0): give --rig-sigma-mm or --pixel-sigma-px");
        model[i].llt = llt[f];
        c[f] = whitened(o, st[i], model[i], u).squaredNorm();
      }
      model[i].flip = c[1] < c[0];
      model[i].llt = llt[model[i].flip ? 1 : 0];
    }
  }

  double cost(const Unknowns &u, bool robust) const {
    double c = 0;
    for (size_t i = 0; i < st.size(); ++i)
      if (used[i]) {
        const VecX w = whitened(o, st[i], model[i], u);
        const double r = w.norm();
        c += robust ? huber(r, huber_k_for(o, w.size())) : 0.5 * r * r;
      }
    return c;
  }

  // Normal equations (Huber weights when robust) at u.
  void normal_equations(const Unknowns &u, bool robust, Mat12 &H,
                        Vec12 &g) const {
    H.setZero();
    g.setZero();
    for (size_t i = 0; i < st.size(); ++i) {
      if (!used[i])
        continue;
      const VecX r = whitened(o, st[i], model[i], u);
      Eigen::Matrix<double, Eigen::Dynamic, 12> J(r.size(), 12);
      for (int k = 0; k < 12; ++k) {
        Vec12 d = Vec12::Zero();
        const double h = (k % 6) < 3 ? 1e-4 : 1e-7;
        d[k] = h;
        const VecX p = whitened(o, st[i], model[i], moved(u, d));
        d[k] = -h;
        const VecX m = whitened(o, st[i], model[i], moved(u, d));
        J.col(k) = (p - m) / (2 * h);
      }
      const double n = r.norm(), k = huber_k_for(o, r.size());
      const double w = robust && n > k ? k / n : 1.0;
      H += w * J.transpose() * J;
      g += w * J.transpose() * r;
    }
  }

  // Levenberg-Marquardt; returns the iterations taken.
  int refine(Unknowns &u, bool robust) {
    update_models(u);
    double lambda = 1e-3, c = cost(u, robust);
    int it = 0;
    for (; it < o.max_iterations; ++it) {
      Mat12 H;
      Vec12 g;
      normal_equations(u, robust, H, g);
      Mat12 Hd = H;
      Hd.diagonal() *= 1 + lambda;
      const Vec12 d = Hd.ldlt().solve(-g);
      if (!d.allFinite())
        throw Error("hand-eye: the normal equations are singular (is the "
                    "motion diverse enough?)");
      const Unknowns v = moved(u, d);
      const double cv = cost(v, robust);
      if (cv < c) {
        const bool done = c - cv < 1e-12 * (1 + c);
        u = v;
        c = cv;
        lambda = std::max(lambda / 10, 1e-9);
        update_models(u);
        c = cost(u, robust);
        if (done || d.cwiseAbs().maxCoeff() < 1e-11)
          break;
      } else {
        lambda *= 10;
        if (lambda > 1e8)
          break;
      }
    }
    return it;
  }
};

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void check_finite(const std::vector<Station> &st) {
  for (const auto &s : st)
    if (!s.T_base_flange.matrix().allFinite() ||
        !s.T_rig_target.matrix().allFinite())
      throw Error("hand-eye: station " + s.label + " is not finite");
}

// Report the target in the labelling most input stations use (the closed
// form `cf` along with the solution).
void majority_labelling(HandEyeSetup setup, Unknowns &u, Unknowns &cf,
                        std::vector<StationModel> &model, Mat12 &C) {
  size_t flipped = 0;
  for (const auto &m : model)
    flipped += m.flip;
  if (2 * flipped <= model.size())
    return;
  const Eigen::Isometry3d Hz = half_turn_z();
  // eye-to-hand: M H = Y^-1 A (X H); eye-in-hand: M H = X^-1 A^-1 (Y H).
  Mat12 P = Mat12::Identity();
  if (setup == HandEyeSetup::EyeToHand) {
    u.X = u.X * Hz;
    cf.X = cf.X * Hz;
    P.block<3, 3>(3, 3) = Hz.linear();
  } else {
    u.Y = u.Y * Hz;
    cf.Y = cf.Y * Hz;
    P.block<3, 3>(9, 9) = Hz.linear();
  }
  C = P * C * P.transpose();
  for (auto &m : model)
    m.flip = !m.flip;
}

} // namespace

namespace {

// Robust solve, flag, re-solve without the flagged, until the flagged set
// is stable. Returns the data's variance factor (>= 1).
double solve_flagging(Problem &p, Unknowns &u, int &iterations) {
  const size_t n = p.st.size();
  double var_factor = 1;
  for (int round = 0; round < 5; ++round) {
    iterations += p.refine(u, true);
    std::vector<double> chi2(n), dof(n), used_ratio;
    for (size_t i = 0; i < n; ++i) {
      const VecX w = whitened(p.o, p.st[i], p.model[i], u);
      chi2[i] = w.squaredNorm();
      dof[i] = double(w.size());
      if (p.used[i])
        used_ratio.push_back(chi2[i] / chi2_median(dof[i]));
    }
    var_factor = std::max(1.0, median(used_ratio));
    std::vector<bool> next(n);
    size_t kept = 0;
    for (size_t i = 0; i < n; ++i)
      kept += next[i] =
          chi2[i] <= chi2_same_tail(p.o.outlier_chi2, dof[i]) * var_factor;
    if (kept < size_t(p.o.motion.min_stations) || 2 * kept < n)
      throw Error("hand-eye: the stations disagree (" +
                  std::to_string(n - kept) + " of " + std::to_string(n) +
                  " would be outliers): check the pairing of robot rows and "
                  "pose lines, the --rotation format and --setup");
    if (next == p.used)
      break;
    p.used = next;
  }
  // 100: residuals ten times the stated noise are not noise.
  if (var_factor > 100)
    throw Error("hand-eye: the stations do not fit the model (residuals " +
                std::to_string(std::sqrt(var_factor)).substr(0, 5) +
                " times the stated noise): check --setup, the pairing of "
                "robot rows and pose lines, the --rotation format, or raise "
                "the sigma options if the noise is really that large");
  return var_factor;
}

void fill_residuals(const Problem &p, const Unknowns &u, HandEyeResult &r) {
  double sp = 0, sr = 0, sc = 0, spx = 0, dof = 0;
  for (size_t i = 0; i < p.st.size(); ++i) {
    const Station &st = p.st[i];
    StationResidual s;
    s.label = st.label;
    s.used = p.used[i];
    s.half_turn = p.model[i].flip;
    const Vec6 e =
        pose_error(labelled(st, s.half_turn),
                   predict_rig_target(p.o.setup, st.T_base_flange, u.X, u.Y));
    s.position_mm = e.head<3>().norm();
    s.rotation_deg = e.tail<3>().norm() / kDeg;
    const VecX w = whitened(p.o, st, p.model[i], u);
    s.chi2 = w.squaredNorm();
    if (p.o.rig.model) {
      const VecX px = raw_error(p.o, st, s.half_turn, st.T_base_flange, u);
      s.reprojection_px = std::sqrt(px.squaredNorm() / double(px.size() / 2));
    }
    if (s.used) {
      ++r.used;
      sp += s.position_mm * s.position_mm;
      sr += s.rotation_deg * s.rotation_deg;
      spx += s.reprojection_px * s.reprojection_px;
      sc += s.chi2;
      dof += double(w.size());
    }
    r.stations.push_back(s);
  }
  r.flagged = int(p.st.size()) - r.used;
  r.rms_position_mm = std::sqrt(sp / r.used);
  r.rms_rotation_deg = std::sqrt(sr / r.used);
  r.rms_reprojection_px = std::sqrt(spx / r.used);
  r.chi2_per_dof = sc / std::max(1.0, dof - 12);
}

} // namespace

HandEyeResult solve_handeye(const std::vector<Station> &st,
                            const HandEyeOptions &o) {
  check_finite(st);
  const std::string problem = motion_problem(st, o.motion);
  if (!problem.empty())
    throw Error("hand-eye: " + problem);
  const size_t n = st.size();

  // Closed-form start on one consistent labelling.
  const std::vector<bool> flip0 = initial_half_turns(o.setup, st);
  std::vector<Eigen::Isometry3d> A, B;
  for (size_t i = 0; i < n; ++i) {
    A.push_back(st[i].T_base_flange);
    B.push_back(b_of(o.setup, labelled(st[i], flip0[i])));
  }
  const ClosedFormResult cf = closed_form_axyb(A, B);
  Unknowns u{cf.X, cf.Y};
  Problem p{st, o, std::vector<StationModel>(n), std::vector<bool>(n, true)};
  if (o.rig.model) {
    for (const auto &s : st)
      if (s.views.empty())
        throw Error("hand-eye: " + s.label +
                    " has no detections (the reprojection mode needs them "
                    "at every station)");
    if (!(o.pixel_sigma_px > 0))
      p.o.pixel_sigma_px = pooled_pixel_sigma(o.rig, st);
  }
  for (size_t i = 0; i < n; ++i)
    p.model[i].flip = flip0[i];

  HandEyeResult r;
  r.setup = o.setup;
  r.reprojection = o.rig.model != nullptr;
  for (const auto &s : st)
    r.pose_covariances_used +=
        !r.reprojection && o.use_pose_covariance && s.rig_covariance;
  r.pixel_sigma_px = p.o.pixel_sigma_px;
  const double var_factor = solve_flagging(p, u, r.iterations);
  Mat12 H;
  Vec12 g;
  p.update_models(u);
  p.normal_equations(u, false, H, g);
  Mat12 C = H.ldlt().solve(Mat12::Identity()) * var_factor;
  Unknowns start{cf.X, cf.Y};
  majority_labelling(o.setup, u, start, p.model, C);
  r.X_closed_form = start.X;
  r.Y_closed_form = start.Y;
  r.X = u.X;
  r.Y = u.Y;
  r.covariance = C;
  const Vec12 sd = C.diagonal().cwiseMax(0).cwiseSqrt();
  r.X_sigma_mm = sd.segment<3>(0);
  r.X_sigma_deg = sd.segment<3>(3) / kDeg;
  r.Y_sigma_mm = sd.segment<3>(6);
  r.Y_sigma_deg = sd.segment<3>(9) / kDeg;
  fill_residuals(p, u, r);
  return r;
}

} // namespace poscom
