// The symmetry mark of a marked target (TargetGeometry::mark, beyond the
// thesis): after verification the fitted homography puts the mark at one of
// two image positions, its model position under the hypothesis's labelling
// or that position's half-turn image. Where the mark is, the inside of its
// square is dark against the card around it; the other position is plain
// card. Either one position is clearly marked and the other clearly plain,
// which fixes the labelling, or the mark counts as hidden (too small in the
// image, occluded, off the image, a shadow across it) and the detector's
// labelling rule applies.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/detection.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/linear_image.h"

#include <Eigen/Core>

namespace poscom {

struct MarkReading {
  MarkState state = MarkState::kNone;
  /// kFound: the mark is at the half-turn image of its model position, so
  /// the hypothesis's labelling must be half-turned.
  bool half_turn = false;
  /// Inside / surround (surround / inside for light-on-dark) at the model
  /// position and at its half-turn image; NaN where not measured.
  double at_model = 0, at_turned = 0;
};

/// Farthest target-plane point (mm, |x| and |y|) the reading samples: the
/// tracker's regions must hold it, or a crop would hide the mark.
Eigen::Vector2d mark_reach_mm(const TargetMark &mark);

/// Reads the mark of `entry` (kNone when it has none) for a target whose
/// model (mm) -> fit-coordinate homography is `H` in the hypothesis's
/// labelling.
MarkReading read_mark(const LinearImage &img, const DetectorOptions &options,
                      const Eigen::Matrix3d &H, const CatalogEntry &entry);

} // namespace poscom
