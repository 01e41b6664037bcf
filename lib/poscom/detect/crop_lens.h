// The lens of a crop: a detector run on a cv::Mat view of part of a frame
// sees pixel (x, y) of the view where the frame has (x + x0, y + y0). When
// edges are corrected for distortion (a camera or a lens in the options),
// the correction must be applied at the frame position, so the view's
// detector gets this lens: shift to the frame, correct there, shift back.
// Without distortion no lens is needed (raw pixels shift exactly).
#pragma once

#include "poscom/core/edge_lens.h"
#include "poscom/detect/detector.h"

#include <opencv2/core.hpp>

namespace poscom {

class CropLens : public EdgeLens {
public:
  /// `frame` holds the camera or lens of the full frame (as the detector
  /// of the full frame has them).
  CropLens(const DetectorOptions &frame, int frame_width, int frame_height);

  /// The crop's top-left pixel in the frame. Not thread-safe: one detector
  /// with this lens runs one crop at a time (the tracker's).
  void set_origin(const cv::Point &origin) { origin_ = origin; }

  std::optional<Eigen::Vector2d>
  raw_to_fit(const Eigen::Vector2d &raw_px) const override;
  std::optional<Eigen::Vector2d>
  fit_to_raw(const Eigen::Vector2d &fit_px) const override;
  int image_width() const override { return width_; }
  int image_height() const override { return height_; }

private:
  DetectorOptions frame_; // only camera and lens are used
  int width_, height_;
  cv::Point origin_;
};

/// Whether the options correct edges for distortion (a crop needs a
/// CropLens then).
inline bool corrects_lens(const DetectorOptions &o) {
  return o.camera.has_value() || o.lens != nullptr;
}

} // namespace poscom
