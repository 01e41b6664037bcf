// Fine search (thesis 4.3): from a seed, walk along the edge both ways one
// row (or column) at a time, locate each edge point to sub-pixel precision
// and keep the points that share the seed's brightness ratio and polarity.
//
// Sub-pixel location: on the row (or column) crossing the edge, the sum of
// the normalised intensities (v - left) / (right - left) over a window
// equals the distance from the window's far end to the edge. Unlike a
// parabola on the gradient peak this has no sub-pixel phase bias for a
// blurred step, and it needs no interpolation.
#pragma once

#include "poscom/core/worker_pool.h"

#include "poscom/detect/coarse_search.h"
#include "poscom/detect/line_fit.h"

#include <Eigen/Core>
#include <vector>

namespace poscom {

struct EdgePoint {
  /// Edge position in raw image pixels.
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  /// The same in fit coordinates (undistorted ideal pixels when the
  /// intrinsics are known, else raw pixels).
  Eigen::Vector2d fit = Eigen::Vector2d::Zero();
  float dark = 0, bright = 0; // side levels (linear, smoothed)
  /// dark / bright of this profile's own levels: local, so a shadow
  /// boundary along the edge does not mix levels of both sides into it.
  float ratio = 0;
  /// Half extent (px, raw) of the profile window along the scan axis.
  float window_half_px = 0;
};

/// A traced edge piece: points, their line and brightness attributes.
struct EdgeSegment {
  std::vector<EdgePoint> points;
  int axis = 0;        // 0: profiles along rows, 1: along columns
  bool rising = false; // brighter toward +x (axis 0) or +y (axis 1)
  Line2 line;          // in fit coordinates; line.normal points dark -> bright
  float ratio = 0;     // median dark / bright of the points
  double t_min = 0, t_max = 0; // extent of the points along line.dir
  Eigen::Vector2d centre() const {
    return line.point + 0.5 * (t_min + t_max) * line.dir;
  }
  double length() const { return t_max - t_min; }
};

/// Cells of 4x4 pixels already traced; seeds there are skipped.
class TraceMask {
public:
  TraceMask(int width, int height)
      : w_((width >> 2) + 1), width_(width), height_(height),
        cells_(static_cast<size_t>(w_) * ((height >> 2) + 1), 0) {}
  bool used(int x, int y) const { return cells_[index(x, y)] != 0; }
  /// Marks the cells around an edge point: seeds sit on the gradient
  /// maximum, up to a pixel from the sub-pixel edge.
  void mark(int x, int y) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = x + 2 * dx, v = y + 2 * dy;
        if (u >= 0 && v >= 0 && u < width_ && v < height_)
          cells_[index(u, v)] = 1;
      }
  }

private:
  size_t index(int x, int y) const {
    return static_cast<size_t>(y >> 2) * w_ + (x >> 2);
  }
  int w_, width_, height_;
  std::vector<uint8_t> cells_;
};

/// Fits the segment's line (normal dark -> bright), ratio and extent;
/// false when too few points are consistent.
bool finish_segment(const DetectorOptions &options, EdgeSegment &seg);

/// Trace the edge through `seed` and append its straight pieces to `out`
/// (none if it is too short or not a clean step; more than one where the
/// trace went round a corner). Marks the traced pixels in `mask`. Returns
/// the number of segments appended.
int trace_edge(const LinearImage &img, const EdgeSeed &seed,
               const DetectorOptions &options, TraceMask &mask,
               std::vector<EdgeSegment> &out);

/// The same trace, the pixels to mark appended to `traced` instead: a
/// trace depends on the image and the seed only, never on the mask, so it
/// can run ahead of the mask on another thread.
int trace_edge(const LinearImage &img, const EdgeSeed &seed,
               const DetectorOptions &options,
               std::vector<Eigen::Vector2i> &traced,
               std::vector<EdgeSegment> &out);

/// The fine search from every seed (coarse_search.h) in order: a seed on an
/// edge already traced is skipped (counted in stats.seeds_already_traced),
/// and segments whose ratio no target in [ratio_lo, ratio_hi] can have are
/// dropped. With `pool`, bands of the frame are traced ahead on its
/// threads; the segments are the same, in the same order.
std::vector<EdgeSegment>
fine_search_all(const LinearImage &img, const std::vector<EdgeSeed> &seeds,
                const DetectorOptions &options, double ratio_lo,
                double ratio_hi, const WorkerPool *pool, DetectorStats &stats);

/// Index ranges [first, last] of the straight runs of a chain of points
/// (Douglas-Peucker): a run is split where a point lies farther from the
/// chord than tolerance_px + relative * chord length. The corner point and
/// `corner_skip` neighbours each side are left out (the blur of the other
/// edge reaches them).
std::vector<std::pair<int, int>>
straight_runs(const std::vector<Eigen::Vector2d> &pts, double tolerance_px,
              double relative, int corner_skip);

/// One edge point on the profile across an edge at scan position b (axis
/// 0: along row y = b; axis 1: along column x = b), for an edge of slope
/// da/db expected near a_pred: the fine search's measurement for a single
/// profile (its own side levels, no smoothing along the edge). `rising`:
/// brighter toward +a. False when the window leaves the image, has too
/// little contrast, is saturated, or the edge is not inside it.
bool measure_edge_point(const LinearImage &img, int axis, double a_pred, int b,
                        double slope, const DetectorOptions &options,
                        EdgePoint &out, bool &rising);

} // namespace poscom
