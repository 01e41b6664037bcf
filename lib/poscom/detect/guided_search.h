// Guided search: edge points measured across a predicted edge, where the
// fine search traced too little of it.
//
// The short sides of thin or strongly tilted stripes (8-16 px in the image)
// and the edges of dim targets often give no traced segment (too few
// points between the corners' blur, or a trace that stops early) although
// the edge is plainly there. Once a hypothesis predicts where such an edge
// runs, the verification measures it directly: at every row (or column)
// across the predicted part, the strongest step of the right polarity
// within the search distance, then the fine search's sub-pixel profile
// (thesis 4.3) on it.
#pragma once

#include "poscom/detect/fine_search.h"

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace poscom {

/// The image axis the profiles across an edge of normal n run along (as in
/// the fine search): 0 = rows, 1 = columns.
inline int profile_axis(const Eigen::Vector2d &n) {
  return std::abs(n.x()) >= std::abs(n.y()) ? 0 : 1;
}

/// Edge points of the edge from A to B (fit coordinates) whose dark side is
/// toward -n, found within search_px of the line, with a dark / bright
/// ratio within options.trace_ratio_tolerance of `ratio`. Appended to
/// `out`; the caller applies its own distance and end-margin tests.
void guided_edge_points(const LinearImage &img, const Eigen::Vector2d &A,
                        const Eigen::Vector2d &B, const Eigen::Vector2d &n,
                        float ratio, double search_px,
                        const DetectorOptions &options,
                        std::vector<EdgePoint> &out);

/// The same for a part too short for profiles along an image axis: the
/// ends of stripes under 12 px wide seen at an angle, where a window along
/// the axis crosses the long edges' blur at every row. Profiles run along n
/// itself (bilinear samples every 0.5 px), one per pixel of the part at
/// least clearance_px from its ends; the edge is the crossing of the mean
/// of the levels 2.5 px either side of the strongest step. Their
/// window_half_px is 0: the window does not reach along the part.
void oriented_edge_points(const LinearImage &img, const Eigen::Vector2d &A,
                          const Eigen::Vector2d &B, const Eigen::Vector2d &n,
                          float ratio, double search_px, double clearance_px,
                          const DetectorOptions &options,
                          std::vector<EdgePoint> &out);

} // namespace poscom
