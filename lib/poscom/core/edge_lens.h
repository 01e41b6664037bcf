// Where straight edges are straight. The detector fits its lines in "fit"
// pixels, those of a distortion-free camera of the same size, and reports
// vertices in raw (measured) pixels. Each camera model of lib/poscom/stereo
// implements the mapping (pinhole: OpenCV distortion; thesis DLT: its lens
// polynomial), so the detector needs none of them.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace poscom {

class EdgeLens {
public:
  virtual ~EdgeLens() = default;
  /// Raw pixel -> fit pixel; nullopt where the correction does not converge.
  virtual std::optional<Eigen::Vector2d>
  raw_to_fit(const Eigen::Vector2d &raw_px) const = 0;
  /// Fit pixel -> raw pixel; nullopt where the inverse does not converge.
  virtual std::optional<Eigen::Vector2d>
  fit_to_raw(const Eigen::Vector2d &fit_px) const = 0;
  /// The image size the correction was calibrated for (px).
  virtual int image_width() const = 0;
  virtual int image_height() const = 0;
};

} // namespace poscom
