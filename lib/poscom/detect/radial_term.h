// A target's own radial lens term, for frames whose lens is not given.
//
// Without intrinsics the detector fits straight lines in raw pixels, and a
// lens bends every edge: on the distorted recall class (k1 -0.25..0.25)
// the vertices keep an error of 0.036 px RMS against 0.0085 px on the
// plain class. The target's own edges say how much they bend. One radial
// term about the frame's centre c,
//
//   fit = c + (raw - c) (1 + lambda |raw - c|^2 / s^2),   s: half diagonal,
//
// is probed by the edge model fit of the target's six lines (edge_fit.h:
// one Gauss-Newton step in lambda from the straight fit, each line's own
// parameters eliminated). Where the pixels determine it (it stands out of
// their noise and bends an edge by more than the fit's precision), the
// target's edge model fit and checks run again in those coordinates, and
// its vertices come back to raw pixels through the same term. (The fine
// search's edge points cannot tell it: their errors are correlated along
// the edge over the level smoothing's 20 points, and on the palest id they
// bent lines that are straight by 0.02-0.07 px.) The term is local to the
// target: it stands in for the lens near it, whatever the lens's own model and
// centre.
#pragma once

#include "poscom/core/edge_lens.h"
#include "poscom/detect/edge_fit.h"
#include "poscom/detect/frame_placement.h"

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

namespace poscom {

/// The radial map above, in view pixels.
class RadialTermLens : public EdgeLens {
public:
  RadialTermLens(const FramePlacement &frame, double lambda);

  std::optional<Eigen::Vector2d>
  raw_to_fit(const Eigen::Vector2d &raw_px) const override;
  std::optional<Eigen::Vector2d>
  fit_to_raw(const Eigen::Vector2d &fit_px) const override;
  int image_width() const override { return width_; }
  int image_height() const override { return height_; }
  double lambda() const { return lambda_; }

private:
  Eigen::Vector2d centre_;
  double k_;      // lambda / s^2
  double lambda_; // dimensionless: the term at the frame's corner
  int width_, height_;
};

/// The probe of this term for the edge model fit, in view pixels.
EdgeFitRadialProbe radial_probe(const FramePlacement &frame);

/// The largest departure from straight (px) the term `lambda` gives any of
/// the lines along `spans` (fit coordinates), each line's own straight
/// part removed: the bend it corrects.
double radial_term_bend_px(const std::array<std::vector<EdgeSpan>, 6> &spans,
                           const EdgeFitRadialProbe &probe, double lambda);

} // namespace poscom
