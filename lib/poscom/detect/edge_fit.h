// Edge model fit: a verified target's lines refined from the pixels
// themselves. Each model line is fitted as a blurred step, every pixel
// within a few pixels of it contributing,
//
//   I(p) = dark + (bright - dark) Phi((n . p - c) / s),
//
// by Gauss-Newton over the line's angle and offset, the two levels and the
// blur width s, with Tukey weights so that a speck or a shadow boundary
// across the edge loses its pixels instead of bending the line. The fine
// search's profiles measure one position per row from a few pixels each;
// this uses all of them, and the bound of the vertices (bench_crb: 0.005
// px RMS on the plain class) is a factor 3 below what the profiles reach.
#pragma once

#include "poscom/detect/line_fit.h"
#include "poscom/detect/linear_image.h"

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

namespace poscom {

/// A stretch A -> B of a model line whose pixels are used.
struct EdgeSpan {
  Eigen::Vector2d A, B;
};

/// The lens correction between raw pixels and fit coordinates, where there
/// is one (fit_coordinates.h).
struct EdgeFitLens {
  std::function<Eigen::Vector2d(const Eigen::Vector2d &)> fit_to_raw;
  std::function<std::optional<Eigen::Vector2d>(const Eigen::Vector2d &)>
      raw_to_fit;
};

/// A radial lens term probed by the fit (radial_term.h): fit coordinates p
/// would move by lambda k |p - centre|^2 (p - centre).
struct EdgeFitRadialProbe {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double k = 0; // per px^2
};

struct EdgeFitStats {
  int pixels = 0, iterations = 0;
  double blur_px = 0;
  /// Standard error (px) of the refined line's position at its ends, from
  /// the fit's normal equations and the pixels' robust noise scale: what
  /// the image noise alone leaves of the line's uncertainty; -1 when the
  /// equations are singular.
  double end_sigma_px = 0;
  /// With a probe: the line's share of the normal equation of lambda at
  /// lambda = 0, the line's own parameters eliminated (Schur complement)
  /// and scaled by 1 / noise^2. Over the lines of a target, lambda =
  /// sum(radial_gradient) / sum(radial_information), with standard error
  /// 1 / sqrt(sum(radial_information)).
  double radial_information = 0, radial_gradient = 0;
};

/// The line through `spans` (fit coordinates) refined from the image, its
/// normal pointing dark -> bright. Without `lens` raw pixels are the fit
/// coordinates; with it each pixel is mapped into them, where edges are
/// straight. Pixels near any line of `others` are left out (the corners'
/// blur). nullopt when too few pixels, no convergence, or a result far from
/// the start (the caller then keeps the start).
std::optional<Line2> fit_edge_model(const LinearImage &img, const Line2 &start,
                                    const std::vector<EdgeSpan> &spans,
                                    const std::vector<Line2> &others,
                                    const EdgeFitLens *lens = nullptr,
                                    EdgeFitStats *stats = nullptr,
                                    const EdgeFitRadialProbe *probe = nullptr);

} // namespace poscom
