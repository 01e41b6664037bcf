// The geometry of tracking (tracker.h): what the detector reads of a
// target with given vertices, the boxes on the coarse search's scan grid
// that hold it, and the vertex-set tests the tracker matches with.
#pragma once

#include "poscom/core/target.h"
#include "poscom/detect/detector.h"

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

namespace poscom {

using Vertices = std::array<Eigen::Vector2d, TargetGeometry::kVertexCount>;

Eigen::Vector2d mean_of(const Vertices &v);

/// The detection's vertices in the labelling (as is, or the half turn)
/// closest to `ref`: the detector's labelling rule flips when the target
/// turns through vertical, the motion does not.
Vertices aligned_to(const Vertices &d, const Vertices &ref);

/// Distance of the vertices from the edges of `r` that are not the
/// frame's: of two copies of one target found in overlapping regions, the
/// one farther inside its region is the one a full frame would give.
double clearance(const Vertices &v, const cv::Rect &r, const cv::Size &frame);

bool inside_hull(const Vertices &v, const Eigen::Vector2d &p);

/// Every vertex inside the frame.
bool all_inside(const Vertices &v, const cv::Size &frame);

/// What the detector reads of a target with these vertices: the stripes
/// and the surround its verification samples (up to half a stripe width
/// outside, verification.cpp), a marked target's mark, grown by the probe
/// reach. Box corners x0, y0, x1, y1 and the largest distance from the
/// centre.
struct RegionExtent {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300, r = 0;
};
RegionExtent region_extent(const DetectorOptions &o, const Vertices &v,
                           const TargetGeometry &g);

/// The box on the scan grid, clipped to the frame; empty when (nearly)
/// outside. The coarse search scans every k-th line from k / 2 and the
/// trace mask has 4 px cells: a region starting on both grids sees the
/// frame's seeds and skips the same ones.
cv::Rect grid_aligned(const DetectorOptions &o, double x0, double y0, double x1,
                      double y1, const cv::Size &frame);

/// The card's box: where a tracked target changes the frame. The vertices'
/// box grown by the card margin at the target's largest scale, times 1.5
/// (a card turned by 45 deg reaches sqrt(2) margins beyond its stripes'
/// box; perspective): the cells it clears are 32 px anyway, and a
/// homography per box cost more than the frame comparison.
cv::Rect card_box(const DetectorOptions &o, const Vertices &v,
                  const TargetGeometry &g, const cv::Size &frame);

} // namespace poscom
