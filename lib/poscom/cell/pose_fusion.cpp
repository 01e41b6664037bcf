#include "poscom/cell/pose_fusion.h"

#include "poscom/stereo/pose_fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace poscom {

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kDegPerRad = 180.0 / M_PI;

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d &R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d rotation_exp(const Eigen::Vector3d &r) {
  const double a = r.norm();
  return a < 1e-15 ? Eigen::Matrix3d::Identity()
                   : Eigen::AngleAxisd(a, r / a).toRotationMatrix();
}

double angle_deg(const Eigen::Matrix3d &A, const Eigen::Matrix3d &B) {
  return Eigen::AngleAxisd(A * B.transpose()).angle() * kDegPerRad;
}

bool is_marked(const TargetPose &p) {
  return p.symmetry == "marked" || p.symmetry == "continued:marked";
}

// A rig's pose with its information matrix (covariance widened by the
// rig's placement uncertainty).
struct Weighted {
  const RigPose *source = nullptr;
  TargetPose pose; // in the common labelling
  Matrix6 information = Matrix6::Identity();
};

struct Mean {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Matrix6 covariance = Matrix6::Zero();
};

// Information-weighted mean on the manifold (Gauss-Newton; 2-3 steps for
// poses within a few mm and tenths of a degree of each other).
Mean weighted_mean(const std::vector<const Weighted *> &xs) {
  Mean m;
  m.p = xs[0]->pose.position_mm();
  m.R = xs[0]->pose.rotation();
  Matrix6 H = Matrix6::Zero();
  for (int it = 0; it < 10; ++it) {
    H.setZero();
    Vector6 b = Vector6::Zero();
    for (const Weighted *x : xs) {
      Vector6 d;
      d.head<3>() = x->pose.position_mm() - m.p;
      d.tail<3>() = rotation_vector(x->pose.rotation() * m.R.transpose());
      H += x->information;
      b += x->information * d;
    }
    const Vector6 step = H.ldlt().solve(b);
    m.p += step.head<3>();
    m.R = rotation_exp(step.tail<3>()) * m.R;
    // 1e-7 mm and 1e-10 rad: far below the 4-6 decimals of a line.
    if (step.head<3>().norm() < 1e-7 && step.tail<3>().norm() < 1e-10)
      break;
  }
  m.covariance = H.inverse();
  return m;
}

// The pose's covariance widened by the rig's placement. A line read back at
// 4 digits may be indefinite by 1e-4 of its scale (the reader refuses
// worse): the rig sigmas (0.2 mm against 0.01-0.05 mm) swamp that; when
// the user sets them to 0, a floor of 1e-6 mm / 1e-6 deg, and the diagonal
// alone if the sum is still not positive definite.
Matrix6 information_of(const std::optional<Matrix6> &covariance,
                       const PoseFusionOptions &opts) {
  const double s_mm = std::max(opts.rig_sigma_mm, 1e-6);
  const double s_rad = std::max(opts.rig_sigma_deg, 1e-6) / kDegPerRad;
  const Vector6 placement(s_mm * s_mm, s_mm * s_mm, s_mm * s_mm, s_rad * s_rad,
                          s_rad * s_rad, s_rad * s_rad);
  Matrix6 C = covariance.value_or(Matrix6::Zero());
  C.diagonal() += placement;
  const Eigen::LLT<Matrix6> llt(C);
  if (llt.info() == Eigen::Success)
    return llt.solve(Matrix6::Identity());
  const Vector6 d = C.diagonal().cwiseMax(placement);
  return d.cwiseInverse().asDiagonal();
}

Weighted weighted(const RigPose &rp, const Eigen::Matrix3d &reference,
                  const PoseFusionOptions &opts) {
  Weighted w;
  w.source = &rp;
  w.pose = rp.pose;
  if (!is_marked(rp.pose) &&
      nearer_after_half_turn(rp.pose.rotation(), reference)) {
    Eigen::Isometry3d Rz = Eigen::Isometry3d::Identity();
    Rz.linear() = Eigen::Vector3d(-1, -1, 1).asDiagonal();
    w.pose.T_ref_target = rp.pose.T_ref_target * Rz;
    for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
      w.pose.vertices_mm[i] = rp.pose.vertices_mm[TargetGeometry::kHalfTurn[i]];
  }
  w.information = information_of(w.pose.covariance, opts);
  return w;
}

RigOffset offset_from(const Weighted &x, const Mean &others,
                      const PoseFusionOptions &opts) {
  RigOffset o;
  o.rig = x.source->rig;
  o.position_mm = (x.pose.position_mm() - others.p).norm();
  o.rotation_deg = angle_deg(x.pose.rotation(), others.R);
  o.disagrees = o.position_mm > opts.max_disagreement_mm ||
                o.rotation_deg > opts.max_disagreement_deg;
  return o;
}

// How far beyond the limits an offset is (> 1: disagrees).
double excess(const RigOffset &o, const PoseFusionOptions &opts) {
  return std::max(o.position_mm / opts.max_disagreement_mm,
                  o.rotation_deg / opts.max_disagreement_deg);
}

// Offset of each of `kept` from the mean of the others.
std::vector<RigOffset> leave_one_out(const std::vector<const Weighted *> &kept,
                                     const PoseFusionOptions &opts) {
  std::vector<RigOffset> out;
  for (size_t i = 0; i < kept.size(); ++i) {
    std::vector<const Weighted *> others;
    for (size_t k = 0; k < kept.size(); ++k)
      if (k != i)
        others.push_back(kept[k]);
    out.push_back(offset_from(*kept[i], weighted_mean(others), opts));
  }
  return out;
}

TargetPose combined_pose(const std::vector<const Weighted *> &kept,
                         const Mean &m) {
  TargetPose p = kept[0]->pose;
  p.T_ref_target.linear() = m.R;
  p.T_ref_target.translation() = m.p;
  p.covariance = m.covariance;
  p.rms_mm = p.reprojection_px = 0;
  for (auto &v : p.vertices_mm)
    v.setZero();
  for (const Weighted *x : kept) {
    for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
      p.vertices_mm[i] += x->pose.vertices_mm[i] / double(kept.size());
    p.rms_mm += x->pose.rms_mm / double(kept.size());
    p.reprojection_px += x->pose.reprojection_px / double(kept.size());
  }
  p.angle_deg = in_plane_angle_deg(p.vertices_mm[0], p.vertices_mm[5]);
  return p;
}

} // namespace

bool nearer_after_half_turn(const Eigen::Matrix3d &R,
                            const Eigen::Matrix3d &reference) {
  const Eigen::Matrix3d turned = R * Eigen::Vector3d(-1, -1, 1).asDiagonal();
  return angle_deg(turned, reference) < angle_deg(R, reference);
}

FusedTarget fuse_target(const std::vector<RigPose> &poses,
                        const PoseFusionOptions &opts,
                        const std::optional<Eigen::Matrix3d> &previous) {
  // The labelling: a read mark is the truth; else the last fused pose's.
  const auto marked =
      std::find_if(poses.begin(), poses.end(),
                   [](const RigPose &p) { return is_marked(p.pose); });
  Eigen::Matrix3d reference = poses.front().pose.rotation();
  std::string symmetry = poses.front().pose.symmetry;
  if (marked != poses.end()) {
    reference = marked->pose.rotation();
    symmetry = "marked";
  } else if (previous) {
    reference = *previous;
    symmetry = "continued";
  }
  std::vector<Weighted> all;
  all.reserve(poses.size());
  for (const RigPose &rp : poses)
    all.push_back(weighted(rp, reference, opts));

  std::vector<const Weighted *> kept;
  for (const Weighted &w : all)
    kept.push_back(&w);
  FusedTarget out;
  // With three or more rigs the odd one out can be named: drop the worst
  // while it disagrees with the rest. Two rigs that disagree cannot be told
  // apart (flagged as inconsistent below).
  while (kept.size() >= 3) {
    const std::vector<RigOffset> off = leave_one_out(kept, opts);
    size_t worst = 0;
    for (size_t i = 1; i < off.size(); ++i)
      if (excess(off[i], opts) > excess(off[worst], opts))
        worst = i;
    if (!off[worst].disagrees)
      break;
    out.left_out.push_back(kept[worst]->source->rig);
    kept.erase(kept.begin() + long(worst));
  }
  const Mean m = weighted_mean(kept);
  out.pose = combined_pose(kept, m);
  out.pose.symmetry = symmetry;
  for (const Weighted *x : kept)
    out.rigs.push_back(x->source->rig);
  if (all.size() >= 2) {
    out.offsets = leave_one_out(kept, opts);
    for (const Weighted &w : all)
      if (std::find(kept.begin(), kept.end(), &w) == kept.end())
        out.offsets.push_back(offset_from(w, m, opts));
  }
  out.consistent = !(kept.size() == 2 && out.offsets[0].disagrees);
  return out;
}

} // namespace poscom
