// Verification of a target hypothesis against the target model: the six
// model lines are refitted from the edge points near them, the eight
// vertices must fit a homography of the model, and the stripes must be dark
// and the gap and surround bright where the model says (thesis figures
// 4.12 and 4.13 were accepted because nothing like this was checked).
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/detect/photometric_check.h"
#include "poscom/detect/target_graph.h"

#include <optional>

namespace poscom {

/// A verified target in fit coordinates, before identification.
struct VerifiedTarget {
  std::array<Eigen::Vector2d, TargetGeometry::kVertexCount> vertices_fit;
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity(); // from the 8 vertices
  double homography_rms_px = 0;
  double photometric_agreement = 0;
  double min_coverage = 0;
  /// dark / bright of every supporting edge point (identification).
  std::vector<float> point_ratios;
  /// The two side levels (linear) of the same points: the response
  /// estimate (response_estimate.h) re-reads them under other responses.
  std::vector<float> point_dark, point_bright;
  int edge_points = 0;
  /// The lines' standard error at their ends from the image noise (RMS
  /// over the six; the edge model fit's, or the edge points' for a line it
  /// left): the homography residual that noise explains.
  double line_sigma_px = 0;
  /// The six model lines the vertices come from, and the hypothesis's
  /// stripe ratio (refine_verified starts from them).
  std::array<Line2, 6> lines;
  /// The radial term (radial_term.h) the target was refined with; 0: none.
  /// With a term, vertices_fit are raw pixels mapped back through it and H
  /// is refitted to them (it serves sampling: the mark, the centre), while
  /// homography_rms_px and line_sigma_px are those of the term's
  /// coordinates, where the model fits.
  double radial_term = 0;
  float ratio = 0;
};

/// Refit from the edge points, check geometry and photometry. On failure
/// returns nullopt and sets `why`.
std::optional<VerifiedTarget>
verify_hypothesis(const TargetHypothesis &h, const TargetGeometry &geometry,
                  const std::vector<EdgeSegment> &segments,
                  const LinearImage &img, const DetectorOptions &options,
                  DetectorRejection &why);

/// The verified target's lines refitted from the pixels across them
/// (DetectorOptions::edge_model_fit, edge_fit.h), its vertices and
/// homography from those, and the checks of verify_hypothesis run again.
/// Costs about 0.15 ms per target, so it runs only on the target a stripe's
/// hypotheses chose, not on each hypothesis. A line that does not converge
/// keeps its edge-point fit; false (and `why`) when the refitted target
/// fails a check.
bool refine_verified(VerifiedTarget &target, const TargetGeometry &geometry,
                     const LinearImage &img, const DetectorOptions &options,
                     DetectorRejection &why);

} // namespace poscom
