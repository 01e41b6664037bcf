// The edge points that support one part of a model line in verification:
// the fine search's traced points near it, clear of the crossing edges'
// blur, or the guided search's where the traces cover too little of it.
#pragma once

#include "poscom/detect/detector.h"
#include "poscom/detect/fine_search.h"
#include "poscom/detect/linear_image.h"

#include <Eigen/Core>
#include <vector>

namespace poscom {

struct Support {
  std::vector<Eigen::Vector2d> pts;
  std::vector<float> ratios, darks, brights;
  double covered_px = 0, usable_px = 0;
};

// One part A->B of a model line in the image: its normal (dark -> bright)
// and the directions of the edges that cross it at A and at B.
struct Part {
  Eigen::Vector2d A, B, u, n, cross_a, cross_b;
  double len = 0;
};

/// Adds to `s` the edge points of `segs` near part `q` (within `tol`, of
/// the hypothesis's `ratio`), or the guided search's when they cover less
/// than half of its usable length.
void gather_part(const Part &q, float ratio, double tol,
                 const std::vector<const EdgeSegment *> &segs,
                 const LinearImage &img, const DetectorOptions &o, Support &s);

} // namespace poscom
