// Target graph (thesis 4.3, figure 4.1c): edge segments of one brightness
// ratio that bound a dark quadrilateral form a stripe candidate; each
// stripe, with the target model, predicts where the whole target must be
// (4 hypotheses: which corner is v0).
#pragma once

#include "poscom/core/target.h"
#include "poscom/detect/fine_search.h"

#include <Eigen/Core>
#include <array>
#include <vector>

namespace poscom {

/// A dark quadrilateral bounded by 4 segments (two pairs of nearly parallel
/// lines, normals pointing outward).
struct StripeCandidate {
  std::array<int, 4> segments{};
  /// Corners in image order, counter-clockwise as seen in the image
  /// (signed area < 0 in x-right / y-down numbers).
  std::array<Eigen::Vector2d, 4> corners;
  float ratio = 0;
  int points = 0; // edge points of the 4 segments
};

/// Stripe candidates from the traced segments, strongest (most edge
/// points) first, near-duplicates (same corners within 2 px) merged. Two
/// sides of one stripe are at most `max_span_px` apart
/// (stripe_span_limit()). At most options.max_graph_tests side pairs and
/// pairs of pairs are examined (a frame full of stripe-like texture would
/// otherwise cost seconds); when the budget runs out the candidates found
/// so far are returned and `*truncated` is set.
std::vector<StripeCandidate>
find_stripe_candidates(const std::vector<EdgeSegment> &segments,
                       const DetectorOptions &options, double max_span_px,
                       bool *truncated = nullptr);

/// options.max_stripe_span_px, or when that is 0 the span for an image of
/// this size: 45 % of its larger side, at least 160 px.
double stripe_span_limit(const DetectorOptions &options, int width, int height);

/// A guess of where the whole target is: model (mm) -> fit pixels.
struct TargetHypothesis {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  float ratio = 0;
  int stripe = -1; // index of the stripe candidate it came from
};

/// Hypotheses per stripe at most (stripe_hypotheses).
constexpr int kStripeHypotheses = 4;

/// The 4 labellings of a stripe as stripe 0 of `geometry` (mirror images
/// excluded: the printed face is the one seen), each by an affine map of
/// the stripe's corners, or by their homography where the stripe is large
/// and perspective moves the other stripe by more than a pixel.
std::vector<TargetHypothesis> stripe_hypotheses(const StripeCandidate &stripe,
                                                int index,
                                                const TargetGeometry &geometry);

} // namespace poscom
