// Photometric checks of a target hypothesis: the stripes dark and the gap
// and surround bright where the target model puts them, through the
// hypothesis's homography, at the stripe's brightness ratio. Shadows of a
// cell's thin objects (0.5 of the light, 0.25 where two cross) are allowed
// for: a sample pair that one shadow explains says nothing, and whole
// regions may lie in one; a dark card beyond the stripes' ends, where a
// chessboard is dark, is never explained so.
#pragma once

#include "poscom/core/target.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/linear_image.h"
#include "poscom/detect/target_graph.h"

#include <Eigen/Core>

namespace poscom {

/// Cheap test before the refit: centres of both stripes dark against the
/// gap and the surround beyond, with about the stripe's ratio.
bool quick_photometric_check(const TargetHypothesis &h,
                             const TargetGeometry &geometry,
                             const LinearImage &img,
                             const DetectorOptions &options);

/// Fraction of the (stripe, card) sample pairs at the same model height
/// that agree with `ratio` under H (model mm -> fit pixels), pairs a
/// shadow explains left out; 0 when fewer than 12 pairs count.
double photometric_agreement(const Eigen::Matrix3d &H,
                             const TargetGeometry &geometry, float ratio,
                             const LinearImage &img,
                             const DetectorOptions &options);

} // namespace poscom
