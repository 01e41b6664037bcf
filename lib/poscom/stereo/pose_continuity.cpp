#include "poscom/stereo/pose_continuity.h"

#include "poscom/stereo/pose_fit.h"

#include <Eigen/Geometry>
#include <algorithm>

namespace poscom {

namespace {

constexpr const char *kContinued = "continued:";
constexpr const char *kMarked = "marked";

double rotation_angle(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

} // namespace

void half_turn_pose(TargetPose &p, const TargetGeometry &g) {
  Eigen::Isometry3d Rz = Eigen::Isometry3d::Identity();
  Rz.linear() = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  p.T_ref_target = p.T_ref_target * Rz;
  const auto old = p.vertices_mm;
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
    p.vertices_mm[i] = old[TargetGeometry::kHalfTurn[i]];
  const auto v = g.vertices_mm();
  p.angle_deg =
      in_plane_angle_deg(p.T_ref_target * v[0], p.T_ref_target * v[5]);
}

PoseContinuity::PoseContinuity(Catalog catalog, ContinuityOptions opts)
    : catalog_(std::move(catalog)), opts_(opts) {}

void PoseContinuity::reset() {
  tracks_.clear();
  reference_.clear();
}

const TargetGeometry &PoseContinuity::geometry(int id) const {
  static const TargetGeometry kDefault{};
  const CatalogEntry *e = catalog_.find(id);
  return e ? e->geometry : kDefault;
}

PoseContinuity::Track *PoseContinuity::nearest_track(const TargetPose &p) {
  Track *best = nullptr;
  double best_mm = opts_.max_jump_mm;
  for (auto &t : tracks_) {
    if (t.id != p.id || t.seen)
      continue;
    const double d = (t.last.position_mm() - p.position_mm()).norm();
    if (d <= best_mm) {
      best_mm = d;
      best = &t;
    }
  }
  return best;
}

// Keeps the labelling of the track: the pose or its half turn, whichever
// rotation is nearer the last published one.
void PoseContinuity::follow(Track &t, TargetPose &p,
                            ContinuityStats &st) const {
  TargetPose turned = p;
  half_turn_pose(turned, geometry(p.id));
  const Eigen::Matrix3d R_last = t.last.rotation();
  if (rotation_angle(R_last, turned.rotation()) <
      rotation_angle(R_last, p.rotation())) {
    p = turned;
    ++st.turned;
  }
  p.symmetry = kContinued + t.first_rule;
  ++st.continued;
}

void PoseContinuity::apply(FramePoses &poses, ContinuityStats *stats) {
  ContinuityStats local;
  ContinuityStats &st = stats ? *stats : local;
  if (poses.reference != reference_) {
    tracks_.clear();
    reference_ = poses.reference;
  }
  ++frame_;
  for (auto &t : tracks_)
    t.seen = false;
  for (auto &p : poses.targets) {
    const bool marked = p.symmetry == kMarked;
    st.marked += marked;
    if (Track *t = nearest_track(p)) {
      if (marked)
        t->first_rule = kMarked;
      else
        follow(*t, p, st);
      t->last = p;
      t->last_frame = frame_;
      t->seen = true;
      continue;
    }
    Track fresh;
    fresh.id = p.id;
    fresh.last = p;
    fresh.first_rule = p.symmetry;
    fresh.last_frame = frame_;
    fresh.seen = true;
    tracks_.push_back(fresh);
    ++st.started;
  }
  const int64_t oldest = frame_ - opts_.max_gap_frames;
  tracks_.erase(
      std::remove_if(tracks_.begin(), tracks_.end(),
                     [&](const Track &t) { return t.last_frame < oldest; }),
      tracks_.end());
}

} // namespace poscom
