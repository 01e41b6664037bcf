// Sub-pixel board corners as the crossing of the two grid lines through
// each corner, each line located by the first moment of the image gradient
// across it.
//
// Why not the gradient-orthogonality corner (cv::cornerSubPix's idea): its
// sums weight each pixel by the gradient squared, and a pixel integrates
// light over its whole area, so a near-axis edge's squared gradient samples
// differently at each sub-pixel phase: the corner moves with the phase by
// up to 0.017 px (noise-free 9x6 renders, blur 0.6 px; 0.005 px rms). The
// first moment of the gradient itself is the same at every phase, because
// the pixel's box and the central difference both vanish at the sampling
// frequency: on the same renders the corners are 0.0015 px rms off (16-bit;
// with 1 DN of noise 0.0043 px against 0.0059).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace poscom {

struct GridLineOptions {
  /// Half-width (px, at least 3) of the band about a grid line whose
  /// gradients locate it: full weight to 2 px, none past 2 band - 2 (a
  /// cosine taper). 0: from the edges' own blur sigma, 1.5 + 2 sigma and at
  /// least 3 (blur 0.6 px: 3; 1.5 px: 4.5).
  double band_px = 0;
  /// How far from a grid line the print is only the two squares' edge, as
  /// a fraction of the corner spacing: a chessboard's whole half square
  /// (0.5), ChArUco the margin before its markers.
  double free_fraction = 0.5;
};

struct GridLineStats {
  int refined = 0;
  /// Kept where they started: an id outside the grid or given twice, a
  /// neighbour missing in both directions of a line, too little room for
  /// the band, a band leaving the image, lines that do not fit, a crossing
  /// more than 1 px from the start.
  int kept = 0;
  /// The edges' blur (px, median over the lines' profiles, less the pixel
  /// and the central difference) and the band used.
  double blur_px = 0;
  double band_px = 0, taper_px = 0;
};

/// Refines each corner in place. `ids[k]` is corner k's index in the
/// grid of inner corners, row-major with `grid_cols` per row and
/// `grid_rows` rows, so its grid neighbours give the two lines' directions
/// and lengths. The starts must be within about a pixel (refine after a
/// cornerSubPix-like refinement).
GridLineStats refine_on_grid_lines(const cv::Mat &gray, int grid_cols,
                                   int grid_rows, const std::vector<int> &ids,
                                   std::vector<cv::Point2f> &px,
                                   const GridLineOptions &o = {});

} // namespace poscom
