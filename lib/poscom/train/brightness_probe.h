// Brightness probes along the boundaries of a target's functional regions
// (thesis 4.2, appendix A): at each probe the edge is located (the thesis's
// "small routine" that moves a user's point onto the actual edge), then the
// minimum and maximum brightness on either side, their ratio and the
// gradient magnitude are read.
#pragma once

#include "poscom/core/detection.h"
#include "poscom/detect/detector.h"

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace poscom {

struct ProbeOptions {
  /// How pixel values relate to light; ratios are taken in linear
  /// intensity, as the catalog defines them.
  CameraResponse response;
  /// Probes per functional region (each stripe), spread over its four
  /// edges in proportion to their length (the thesis took 16).
  int probes_per_region = 16;
  /// Fraction of each edge kept clear at both ends: near a corner the far
  /// side of the probe would see the other edge's blur.
  double end_clearance = 0.2;
  /// Half length (px) of the search along the edge normal for the gradient
  /// maximum; covers vertices that are a pixel or two off.
  double edge_search_px = 3.0;
  /// Distance (px) from the edge to the two brightness readings; beyond the
  /// blur of the edge, capped at 30 % of the stripe width in the image.
  double side_offset_px = 5.0;
  /// Side of the square averaged for one brightness reading (the thesis
  /// software's "Read Pixel" averaged 3 x 3).
  int patch_px = 3;
  /// Linear level (full scale 1) above which a reading is saturated.
  double saturation_level = 0.985;
};

/// One probe, in the layout of appendix A (min brightness, max brightness,
/// ratio, gradient magnitude).
struct BrightnessProbe {
  int stripe = 0; // 0 or 1
  int edge = 0;   // 0..3: v(4s+k) -> v(4s+k+1)
  Eigen::Vector2d edge_px = Eigen::Vector2d::Zero();
  /// Linear brightness in DN of the image's full scale (255 or 65535).
  double min_brightness = 0;
  double max_brightness = 0;
  /// min / max (stripe / surround for dark stripes).
  double ratio = 0;
  /// Sobel 3 x 3 magnitude of the linearised image at the edge (DN).
  double gradient = 0;
};

struct ProbeStats {
  int requested = 0;
  int valid = 0;
  int off_image = 0;
  int saturated = 0;
  /// Probes whose two sides did not differ (no edge found there).
  int no_contrast = 0;
};

/// Probe one target given its 8 vertices (contract order) in `image`
/// (CV_8UC1 / CV_16UC1). Throws poscom::Error for a bad image or options.
std::vector<BrightnessProbe>
probe_target(const cv::Mat &image,
             const std::array<Eigen::Vector2d, TargetGeometry::kVertexCount>
                 &vertices_px,
             const ProbeOptions &options, ProbeStats *stats = nullptr);

/// Linear intensity image (CV_32F) in DN of the input's full scale.
cv::Mat linearize_image(const cv::Mat &image, const CameraResponse &response);

} // namespace poscom
