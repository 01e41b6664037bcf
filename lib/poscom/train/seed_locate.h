// Locating a target that is not in any catalog yet, from a user's seed
// point on one stripe or a rectangle around the card (thesis 4.2: the
// brightness calibration was interactive, "selecting points at the
// boundaries of the targets").
#pragma once

#include "poscom/core/target.h"
#include "poscom/detect/detector.h"

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

namespace poscom {

struct SeedLocateOptions {
  CameraResponse response;
  /// Side of the square searched around a seed (px).
  int window_px = 400;
  /// Smallest stripe (px of area); smaller dark blobs are noise or text.
  double min_stripe_area_px = 64;
  /// The two stripes' areas may differ by this factor (perspective).
  double max_area_factor = 2.0;
  /// A seed may miss the stripe by this much (px).
  int seed_slack_px = 4;
};

struct SeedLocateStats {
  double threshold = 0; // linear, full scale 1
  int dark_regions = 0; // candidate stripes seen
};

using TargetVertices =
    std::array<Eigen::Vector2d, TargetGeometry::kVertexCount>;

/// Vertices (contract order, stripe 0 = smaller image x) of the dark-striped
/// target whose stripe holds `seed_px`. Throws poscom::Error
/// "seed (x, y): ..." when the seed is off the image or on no stripe, or the
/// partner stripe is not found.
TargetVertices locate_target_at_seed(const cv::Mat &image,
                                     const Eigen::Vector2d &seed_px,
                                     const SeedLocateOptions &options,
                                     SeedLocateStats *stats = nullptr);

/// The same for the target inside `rect` (its two largest dark regions).
/// Throws poscom::Error "rect x,y,w,h: ..." when it leaves the image or
/// holds no pair of stripes.
TargetVertices locate_target_in_rect(const cv::Mat &image, const cv::Rect &rect,
                                     const SeedLocateOptions &options,
                                     SeedLocateStats *stats = nullptr);

/// Put two stripe quadrilaterals (any corner order) into the contract
/// order. Shared by both locators.
TargetVertices order_target_vertices(std::array<Eigen::Vector2d, 4> a,
                                     std::array<Eigen::Vector2d, 4> b);

} // namespace poscom
