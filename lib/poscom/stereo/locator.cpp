#include "poscom/stereo/locator.h"

#include "poscom/stereo/pose_continuity.h"
#include "poscom/stereo/pose_fit.h"
#include "poscom/stereo/rig_placement.h"

#include <algorithm>
#include <cmath>

namespace poscom {

const char *to_string(LocateRejection r) {
  switch (r) {
  case LocateRejection::kUnknownId:
    return "unknown-id";
  case LocateRejection::kTriangulation:
    return "triangulation";
  case LocateRejection::kTriangulationResidual:
    return "triangulation-residual";
  case LocateRejection::kRms:
    return "rms";
  case LocateRejection::kReprojection:
    return "reprojection";
  case LocateRejection::kVertexReprojection:
    return "vertex-reprojection";
  case LocateRejection::kInvalidDetection:
    return "invalid-detection";
  case LocateRejection::kNonFinite:
    return "non-finite";
  }
  return "unknown";
}

int LocateStats::rejected_total() const {
  int n = 0;
  for (int r : rejections)
    n += r;
  return n;
}

namespace {

using Reject = std::optional<LocateRejection>;

bool finite_detection(const TargetDetection &d) {
  for (const auto &v : d.vertices_px)
    if (!v.allFinite())
      return false;
  return d.center_px.allFinite();
}

// Drops detections with a non-finite vertex (counted): NaN slips through
// every `x > limit` test and would come out as a NaN pose.
ViewDetections finite_only(const ViewDetections &in, LocateStats &st) {
  ViewDetections out = in;
  out.targets.clear();
  for (const auto &t : in.targets) {
    if (finite_detection(t))
      out.targets.push_back(t);
    else
      st.reject(LocateRejection::kInvalidDetection);
  }
  return out;
}

int duplicate_ids(const ViewDetections &v) {
  int n = 0;
  for (size_t i = 0; i < v.targets.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (v.targets[j].id == v.targets[i].id) {
        ++n;
        break;
      }
  return n;
}

bool finite_pose(const TargetPose &p) {
  if (!p.T_ref_target.matrix().allFinite() || !std::isfinite(p.angle_deg))
    return false;
  for (const auto &v : p.vertices_mm)
    if (!v.allFinite())
      return false;
  return true;
}

// Largest distance (px) between a vertex of the fitted model and its
// detection, over both views; +inf when a vertex does not project.
double worst_vertex_px(const StereoModel &model,
                       const std::vector<Eigen::Vector3d> &mod,
                       const std::vector<Eigen::Vector2d> &pl,
                       const std::vector<Eigen::Vector2d> &pr,
                       const Eigen::Isometry3d &T) {
  double worst = 0;
  for (size_t i = 0; i < mod.size(); ++i)
    for (int view = 0; view < 2; ++view) {
      const auto px = model.project(view, T * mod[i]);
      if (!px)
        return INFINITY;
      const double d = (*px - (view ? pr[i] : pl[i])).norm();
      worst = std::isfinite(d) ? std::max(worst, d) : INFINITY;
    }
  return worst;
}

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
    if (!t || !t->point_mm.allFinite())
      return LocateRejection::kTriangulation;
    if (!(t->reprojection_px <= opts.max_triangulation_px))
      return LocateRejection::kTriangulationResidual;
    tri.push_back(t->point_mm);
    pose.vertices_mm[i] = t->point_mm;
  }
  auto T = fit_rigid(mod, tri);
  if (!T)
    return LocateRejection::kTriangulation;
  std::optional<double> repro =
      opts.refine_on_reprojection
          ? refine_pose_reprojection(model, mod, pl, pr, *T)
          : reprojection_rms_px(model, mod, pl, pr, *T);
  if (!repro)
    return LocateRejection::kTriangulation;
  double ss = 0;
  for (size_t i = 0; i < mod.size(); ++i)
    ss += (*T * mod[i] - tri[i]).squaredNorm();
  pose.id = a.id;
  pose.T_ref_target = *T;
  pose.covariance = pose_covariance(model, mod, pl, pr, *T);
  // The calibration's sigma is the length of a 3D error: a third of its
  // square per axis (isotropic; its depth-heavy shape is not in the file).
  const double cal_sigma = model.calibration_sigma_mm();
  if (pose.covariance && cal_sigma > 0)
    pose.covariance->topLeftCorner<3, 3>().diagonal().array() +=
        cal_sigma * cal_sigma / 3.0;
  pose.rms_mm = std::sqrt(ss / double(mod.size()));
  pose.reprojection_px = *repro;
  // Written as !(x <= limit) so that NaN is rejected too.
  if (!(pose.rms_mm <= opts.max_rms_mm))
    return LocateRejection::kRms;
  if (!(pose.reprojection_px <= opts.max_reprojection_px))
    return LocateRejection::kReprojection;
  if (!(worst_vertex_px(model, mod, pl, pr, *T) <=
        opts.max_vertex_reprojection_px))
    return LocateRejection::kVertexReprojection;
  if (!finite_pose(pose))
    return LocateRejection::kNonFinite;
  return std::nullopt;
}

constexpr const char *kMarked = "marked";

// The labelling a marked target's mark gives the pose (which carries the
// left view's labelling): "marked" and the pose turned to the right view's
// labelling when only that view read the mark; otherwise the suffix the
// convention's name gets. "" for a plain target.
std::string read_marks(const TargetDetection &a, const TargetDetection &b,
                       const StereoPair &pair, const TargetGeometry &g,
                       TargetPose &pose) {
  if (!g.mark.present())
    return "";
  const bool left = a.mark == MarkState::kFound,
             right = b.mark == MarkState::kFound;
  if (left && right && pair.half_turn)
    return " (marks disagree)";
  if (!left && !right)
    return " (mark hidden)";
  if (!left && pair.half_turn)
    half_turn_pose(pose, g);
  return kMarked;
}

// `p.symmetry` holds what read_marks() said: "marked" keeps the pose, else
// the convention applies and the suffix is kept.
void apply_symmetry(TargetPose &p, SymmetryConvention c,
                    const TargetGeometry &g) {
  if (p.symmetry == kMarked) {
    // Unique pose: nothing to choose.
  } else if (c == SymmetryConvention::kReferenceX) {
    const Eigen::Vector3d x = p.T_ref_target.linear().col(0);
    const double lim = std::sin(M_PI / 180.0);
    const bool flip = std::abs(x.x()) > lim ? x.x() < 0 : x.y() < 0;
    if (flip)
      half_turn_pose(p, g);
    p.symmetry = "x-toward-reference-+x" + p.symmetry;
  } else {
    p.symmetry = "left-view-labels" + p.symmetry;
  }
  const auto v = g.vertices_mm();
  p.angle_deg =
      in_plane_angle_deg(p.T_ref_target * v[0], p.T_ref_target * v[5]);
}

void rebase(FramePoses &poses, const Eigen::Isometry3d &T_new_old) {
  for (auto &p : poses.targets)
    move_pose(p, T_new_old);
}

} // namespace

Locator::Locator(std::shared_ptr<const StereoModel> model, Catalog catalog,
                 LocatorOptions opts)
    : model_(std::move(model)), catalog_(std::move(catalog)),
      opts_(std::move(opts)),
      reference_(parse_reference_frame(opts_.reference)) {}

FramePoses Locator::locate(const ViewDetections &left_in,
                           const ViewDetections &right_in,
                           LocateStats *stats) const {
  LocateStats st;
  const ViewDetections left = finite_only(left_in, st);
  const ViewDetections right = finite_only(right_in, st);
  st.duplicate_ids = duplicate_ids(left) + duplicate_ids(right);
  const auto pairs = match_stereo(*model_, left, right, opts_.match, &st.match);
  FramePoses poses;
  poses.reference = model_->reference_frame();
  for (const StereoPair &pair : pairs) {
    const CatalogEntry *entry = catalog_.find(pair.id);
    if (!entry) {
      st.reject(LocateRejection::kUnknownId);
      poses.rejected.push_back(
          {pair.id, to_string(LocateRejection::kUnknownId)});
      continue;
    }
    TargetPose pose;
    const TargetDetection &a = left.targets[pair.left_index],
                          &b = right.targets[pair.right_index];
    const Reject r =
        locate_pair(*model_, opts_, a, b, pair, entry->geometry, pose);
    if (r) {
      st.reject(*r);
      poses.rejected.push_back({pair.id, to_string(*r)});
      continue;
    }
    pose.symmetry = read_marks(a, b, pair, entry->geometry, pose);
    poses.targets.push_back(pose);
  }
  // By id (then left to right): the lines of a stream list the targets in
  // one order whatever order the detector found them in (tracking changes
  // it from frame to frame).
  std::stable_sort(poses.targets.begin(), poses.targets.end(),
                   [](const TargetPose &a, const TargetPose &b) {
                     return a.id != b.id
                                ? a.id < b.id
                                : a.position_mm().x() < b.position_mm().x();
                   });
  express_in_reference(poses, st);
  if (!opts_.output_frame.empty()) {
    if (poses.reference == to_string(reference_))
      move_frame_poses(poses, opts_.T_output_reference, opts_.output_frame);
    else if (st.reference_problem.empty())
      st.reference_problem = "'" + opts_.output_frame + "' is known from '" +
                             to_string(reference_) + "', the poses are in '" +
                             poses.reference + "'";
  }
  // The change of reference can still produce NaN (a degenerate world fit):
  // such a pose is never published.
  for (size_t i = poses.targets.size(); i-- > 0;)
    if (!finite_pose(poses.targets[i])) {
      st.reject(LocateRejection::kNonFinite);
      poses.rejected.push_back(
          {poses.targets[i].id, to_string(LocateRejection::kNonFinite)});
      poses.targets.erase(poses.targets.begin() + long(i));
    }
  st.located = int(poses.targets.size());
  if (stats)
    *stats = st;
  return poses;
}

void Locator::express_in_reference(FramePoses &poses, LocateStats &st) const {
  const FrameKind want = reference_.kind;
  const bool world_wanted =
      want == FrameKind::kAutomatic || want == FrameKind::kWorld;
  const auto geometry = [this](int id) {
    const CatalogEntry *e = catalog_.find(id);
    return e ? e->geometry : TargetGeometry{};
  };
  std::optional<Eigen::Isometry3d> T_world_model;
  if (opts_.world_map && world_wanted)
    T_world_model = place_rig(poses, *opts_.world_map, catalog_,
                              opts_.world_outlier_mm, st);
  const Eigen::Isometry3d T_model_left = model_->reference_from_left();
  const TargetPose *ref_target = nullptr;
  if (T_world_model) {
    rebase(poses, *T_world_model);
    poses.reference = to_string(ReferenceFrame::world(opts_.world_map->frame));
    poses.T_world_left = *T_world_model * T_model_left;
  } else if (want == FrameKind::kTarget) {
    TargetPose *ref = nullptr;
    for (auto &p : poses.targets)
      if (p.id == reference_.target_id)
        ref = &p;
    if (ref) {
      apply_symmetry(*ref, opts_.symmetry, geometry(ref->id));
      rebase(poses, ref->T_ref_target.inverse());
      poses.reference = to_string(reference_);
      ref_target = ref;
    } else {
      st.reference_problem =
          "reference '" + to_string(reference_) + "': target not located";
    }
  } else if (want == FrameKind::kLeftCamera) {
    rebase(poses, T_model_left.inverse());
    poses.reference = to_string(ReferenceFrame::left_camera());
  } else if (world_wanted && model_->world_from_left()) {
    rebase(poses, *model_->world_from_left() * T_model_left.inverse());
    poses.reference = to_string(ReferenceFrame::world());
    poses.T_world_left = *model_->world_from_left();
  } else if (want == FrameKind::kWorld &&
             model_->reference_frame() != to_string(ReferenceFrame::world())) {
    st.reference_problem = "reference 'world': no world map target seen "
                           "and no world_from_left in the calibration";
  }
  // The reference target has its symmetry resolved already (it is the
  // identity now).
  for (auto &p : poses.targets)
    if (&p != ref_target)
      apply_symmetry(p, opts_.symmetry, geometry(p.id));
}

} // namespace poscom
