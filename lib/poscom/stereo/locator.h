// Detections of both views -> 6-DoF poses (thesis 5.3, docs/detector.md
// "Triangulation", docs/calibration-files.md "World map"): pair targets and
// vertices between the views, triangulate, fit the target model, place
// everything in the requested reference frame.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/detection.h"
#include "poscom/core/pose.h"
#include "poscom/core/reference_frame.h"
#include "poscom/stereo/stereo_model.h"
#include "poscom/stereo/world_map.h"

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace poscom {

/// One target seen in both views, with its vertex labelling.
struct StereoPair {
  int id = -1;
  /// Indices into left.targets / right.targets.
  int left_index = -1;
  int right_index = -1;
  /// right_vertex[i] = index of the right-view vertex that images left
  /// vertex i: identity, or TargetGeometry::kHalfTurn when the detector
  /// labelled the two views half a turn apart.
  std::array<int, TargetGeometry::kVertexCount> right_vertex{0, 1, 2, 3,
                                                             4, 5, 6, 7};
  bool half_turn = false;
  /// RMS epipolar distance of the 8 vertex pairs (ideal px).
  double epipolar_rms_px = 0.0;
  /// RMS reprojection error after triangulating the 8 vertices (px).
  double reprojection_px = 0.0;
};

struct MatchOptions {
  /// A vertex pair farther than this from its epipolar line rejects the
  /// pairing (px); a few px tolerates calibration error, much more pairs
  /// stacked instances of one id wrongly.
  double max_epipolar_px = 3.0;
};

struct MatchStats {
  int left_targets = 0;
  int right_targets = 0;
  int pairs = 0;
  /// Left targets whose id has no partner within max_epipolar_px.
  int unmatched_left = 0;
  int unmatched_right = 0;
  /// Pairs whose labelling needed the half turn.
  int half_turns = 0;
};

/// Pair targets by id; several instances of one id are paired by the
/// epipolar constraint (greedy on the smallest RMS distance, one-to-one).
/// Vertices: identity or half-turn labelling, whichever triangulates with
/// the smaller reprojection error.
std::vector<StereoPair> match_stereo(const StereoModel &model,
                                     const ViewDetections &left,
                                     const ViewDetections &right,
                                     const MatchOptions &opts = {},
                                     MatchStats *stats = nullptr);

/// How the half-turn symmetry of the plain target is resolved
/// (TargetPose::symmetry names it). A marked target (catalog "mark") whose
/// mark at least one view read (TargetDetection::mark, and no view reads it
/// half a turn from the other) has a unique pose instead: `symmetry` is
/// "marked". When neither view reads it the convention applies and says
/// why: "<convention> (mark hidden)"; when the views read it half a turn
/// apart, "<convention> (marks disagree)".
enum class SymmetryConvention {
  /// "x-toward-reference-+x": of the two poses T and T * Rz(180 deg), the
  /// one whose target x axis has a non-negative component along the
  /// reference x axis (along +y when x is within 1 deg of perpendicular).
  kReferenceX,
  /// "left-view-labels": keep the detector's vertex labelling of the left
  /// image.
  kLeftView,
};

struct LocatorOptions {
  MatchOptions match;
  SymmetryConvention symmetry = SymmetryConvention::kReferenceX;
  TriangulationOptions triangulation;
  /// Refine the rigid fit on the reprojection error of the 8 vertices in
  /// both views (Gauss-Newton on 6-DoF); off = Kabsch fit only.
  bool refine_on_reprojection = true;
  /// Reject a target whose triangulated vertices are farther than this from
  /// the fitted model (RMS, mm): a wrong id or a wrong vertex.
  double max_rms_mm = 3.0;
  /// Reject a target whose fitted model reprojects worse than this (px).
  double max_reprojection_px = 3.0;
  /// Reject a target when any of its 8 vertex pairs triangulates with a
  /// larger residual than this (RMS over the 4 coordinates, px): one
  /// vertex off its epipolar line, which the rigid fit could average away.
  double max_triangulation_px = 2.0;
  /// Reject a target when any single vertex of the fitted model lands
  /// farther than this from its detection in either view (px). The RMS
  /// limits above let one vertex moved ~5 px along its epipolar line
  /// through with the pose 1.4 mm and 2.7 deg off; the worst vertex does not.
  double max_vertex_reprojection_px = 2.0;
  /// Frame of the output (core/reference_frame.h): "" = automatic ("world"
  /// when the world map placed the rig or the calibration has
  /// world_from_left, else the model's frame), "left-camera", "world",
  /// "model", "target:<id>" or "<id>".
  std::string reference;
  /// Fixed targets of the cell; when at least one is visible the rig is
  /// placed in the cell frame by a rigid fit to all their vertices.
  std::optional<WorldMap> world_map;
  /// A mapped target whose vertices miss the map by more than this after
  /// the fit is dropped and the fit repeated (mm): a moved target.
  double world_outlier_mm = 5.0;
  /// A frame fixed to `reference` the poses end in (the robot base of an
  /// eye-to-hand result of poscom-handeye): its name ("" = none) and
  /// T_output_reference. A frame whose poses are not in `reference` (its
  /// target not seen, ...) stays there, with a reference problem.
  std::string output_frame;
  Eigen::Isometry3d T_output_reference = Eigen::Isometry3d::Identity();
};

/// Why a paired target (or a detection before pairing) got no pose.
enum class LocateRejection {
  kUnknownId,             ///< the id is not in the catalog
  kTriangulation,         ///< a vertex or the model fit did not triangulate
  kTriangulationResidual, ///< a vertex pair beyond max_triangulation_px
  kRms,                   ///< model fit beyond max_rms_mm
  kReprojection,          ///< model reprojection beyond max_reprojection_px
  kVertexReprojection,    ///< one vertex beyond max_vertex_reprojection_px
  kInvalidDetection,      ///< a non-finite vertex or centre, before pairing
  kNonFinite,             ///< the pose came out non-finite (never published)
};
constexpr int kLocateRejectionCount = 8;
/// The reason's name in FramePoses::rejected and the element's reasons
/// ("unknown-id", "triangulation-residual", ...).
const char *to_string(LocateRejection r);

struct LocateStats {
  MatchStats match;
  int located = 0;
  std::array<int, kLocateRejectionCount> rejections{};
  /// Ids seen more than once in one view (paired by the epipolar
  /// constraint; informational, not a rejection by itself).
  int duplicate_ids = 0;
  /// Mapped targets used / dropped as outliers for the rig pose.
  int world_targets_used = 0;
  int world_targets_dropped = 0;
  /// RMS of the mapped vertices after the rig fit (mm).
  double world_fit_rms_mm = 0.0;
  /// Only one mapped target was seen: its half turn cannot be told apart,
  /// the rig pose used the left-view labelling.
  bool world_half_turn_ambiguous = false;
  /// Why the requested reference could not be used (empty when it was).
  std::string reference_problem;

  int rejected(LocateRejection r) const {
    return rejections[static_cast<int>(r)];
  }
  void reject(LocateRejection r) { ++rejections[static_cast<int>(r)]; }
  /// Every rejection of the frame, all reasons together.
  int rejected_total() const;
};

class Locator {
public:
  /// Throws poscom::Error for a reference that names no frame.
  Locator(std::shared_ptr<const StereoModel> model, Catalog catalog,
          LocatorOptions opts = {});

  /// Poses of every paired target; rejected ones are counted in stats.
  FramePoses locate(const ViewDetections &left, const ViewDetections &right,
                    LocateStats *stats = nullptr) const;

  const StereoModel &model() const { return *model_; }
  const Catalog &catalog() const { return catalog_; }
  const LocatorOptions &options() const { return opts_; }

private:
  void express_in_reference(FramePoses &poses, LocateStats &st) const;

  std::shared_ptr<const StereoModel> model_;
  Catalog catalog_;
  LocatorOptions opts_;
  ReferenceFrame reference_;
};

} // namespace poscom
