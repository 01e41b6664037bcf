#include "poscom/stereo/locator.h"

#include "poscom/stereo/pose_fit.h"
#include "poscom/stereo/rig_placement.h"

#include <cmath>

namespace poscom {

namespace {

enum class Reject { kNone, kTriangulation, kRms, kReprojection };

// Triangulate the 8 vertices of a pair, fit the model, refine the pose.
Reject locate_pair(const StereoModel &model, const LocatorOptions &opts,
                   const TargetDetection &a, const TargetDetection &b,
                   const StereoPair &pair, const TargetGeometry &geometry,
                   TargetPose &pose) {
  const auto verts = geometry.vertices_mm();
  std::vector<Eigen::Vector3d> mod(verts.begin(), verts.end()), tri;
  std::vector<Eigen::Vector2d> pl, pr;
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i) {
    pl.push_back(a.vertices_px[i]);
    pr.push_back(b.vertices_px[pair.right_vertex[i]]);
    const auto t = model.triangulate(pl.back(), pr.back(), opts.triangulation);
    if (!t)
      return Reject::kTriangulation;
    tri.push_back(t->point_mm);
    pose.vertices_mm[i] = t->point_mm;
  }
  auto T = fit_rigid(mod, tri);
  if (!T)
    return Reject::kTriangulation;
  std::optional<double> repro =
      opts.refine_on_reprojection
          ? refine_pose_reprojection(model, mod, pl, pr, *T)
          : reprojection_rms_px(model, mod, pl, pr, *T);
  if (!repro)
    return Reject::kTriangulation;
  double ss = 0;
  for (size_t i = 0; i < mod.size(); ++i)
    ss += (*T * mod[i] - tri[i]).squaredNorm();
  pose.id = a.id;
  pose.T_ref_target = *T;
  pose.rms_mm = std::sqrt(ss / double(mod.size()));
  pose.reprojection_px = *repro;
  if (pose.rms_mm > opts.max_rms_mm)
    return Reject::kRms;
  if (pose.reprojection_px > opts.max_reprojection_px)
    return Reject::kReprojection;
  return Reject::kNone;
}

// T * Rz(180 deg) with the vertices relabelled to match.
void half_turn(TargetPose &p) {
  Eigen::Isometry3d Rz = Eigen::Isometry3d::Identity();
  Rz.linear() = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  p.T_ref_target = p.T_ref_target * Rz;
  const auto old = p.vertices_mm;
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
    p.vertices_mm[i] = old[TargetGeometry::kHalfTurn[i]];
}

void apply_symmetry(TargetPose &p, SymmetryConvention c,
                    const TargetGeometry &g) {
  if (c == SymmetryConvention::kReferenceX) {
    const Eigen::Vector3d x = p.T_ref_target.linear().col(0);
    const double lim = std::sin(M_PI / 180.0);
    const bool flip = std::abs(x.x()) > lim ? x.x() < 0 : x.y() < 0;
    if (flip)
      half_turn(p);
    p.symmetry = "x-toward-reference-+x";
  } else {
    p.symmetry = "left-view-labels";
  }
  const auto v = g.vertices_mm();
  p.angle_deg =
      in_plane_angle_deg(p.T_ref_target * v[0], p.T_ref_target * v[5]);
}

void rebase(FramePoses &poses, const Eigen::Isometry3d &T_new_old) {
  for (auto &p : poses.targets) {
    p.T_ref_target = T_new_old * p.T_ref_target;
    for (auto &v : p.vertices_mm)
      v = T_new_old * v;
  }
}

} // namespace

Locator::Locator(std::shared_ptr<const StereoModel> model, Catalog catalog,
                 LocatorOptions opts)
    : model_(std::move(model)), catalog_(std::move(catalog)),
      opts_(std::move(opts)) {}

FramePoses Locator::locate(const ViewDetections &left,
                           const ViewDetections &right,
                           LocateStats *stats) const {
  LocateStats st;
  const auto pairs = match_stereo(*model_, left, right, opts_.match, &st.match);
  FramePoses poses;
  poses.reference = model_->reference_frame();
  for (const StereoPair &pair : pairs) {
    const CatalogEntry *entry = catalog_.find(pair.id);
    if (!entry) {
      ++st.rejected_unknown_id;
      continue;
    }
    TargetPose pose;
    switch (locate_pair(*model_, opts_, left.targets[pair.left_index],
                        right.targets[pair.right_index], pair, entry->geometry,
                        pose)) {
    case Reject::kTriangulation:
      ++st.rejected_triangulation;
      continue;
    case Reject::kRms:
      ++st.rejected_rms;
      continue;
    case Reject::kReprojection:
      ++st.rejected_reprojection;
      continue;
    case Reject::kNone:
      break;
    }
    poses.targets.push_back(pose);
  }
  st.located = int(poses.targets.size());
  express_in_reference(poses, st);
  if (stats)
    *stats = st;
  return poses;
}

void Locator::express_in_reference(FramePoses &poses, LocateStats &st) const {
  const std::string &want = opts_.reference;
  const auto geometry = [this](int id) {
    const CatalogEntry *e = catalog_.find(id);
    return e ? e->geometry : TargetGeometry{};
  };
  std::optional<Eigen::Isometry3d> T_world_model;
  if (opts_.world_map && (want.empty() || want == "world"))
    T_world_model = place_rig(poses, *opts_.world_map, catalog_,
                              opts_.world_outlier_mm, st);
  const Eigen::Isometry3d T_model_left = model_->reference_from_left();
  int ref_id = -1;
  if (want.rfind("target:", 0) == 0) {
    try {
      ref_id = std::stoi(want.substr(7));
    } catch (...) {
      st.reference_problem = "reference '" + want + "': bad target id";
    }
  }
  if (T_world_model) {
    rebase(poses, *T_world_model);
    poses.reference = opts_.world_map->frame;
    poses.T_world_left = *T_world_model * T_model_left;
  } else if (ref_id >= 0) {
    TargetPose *ref = nullptr;
    for (auto &p : poses.targets)
      if (p.id == ref_id)
        ref = &p;
    if (ref) {
      apply_symmetry(*ref, opts_.symmetry, geometry(ref_id));
      rebase(poses, ref->T_ref_target.inverse());
      poses.reference = want;
    } else {
      st.reference_problem = "reference '" + want + "': target not located";
    }
  } else if (want == "left-camera") {
    rebase(poses, T_model_left.inverse());
    poses.reference = "left-camera";
  } else if ((want.empty() || want == "world") && model_->world_from_left()) {
    rebase(poses, *model_->world_from_left() * T_model_left.inverse());
    poses.reference = "world";
    poses.T_world_left = *model_->world_from_left();
  } else if (want == "world" && model_->reference_frame() != "world") {
    st.reference_problem = "reference 'world': no world map target seen "
                           "and no world_from_left in the calibration";
  } else if (!want.empty() && want != "model" && want != "world") {
    st.reference_problem = "reference '" + want + "': unknown";
  }
  for (auto &p : poses.targets)
    if (!(ref_id >= 0 && p.id == ref_id && poses.reference == want))
      apply_symmetry(p, opts_.symmetry, geometry(p.id));
}

} // namespace poscom
