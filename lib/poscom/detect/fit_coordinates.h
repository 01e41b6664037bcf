// Fit coordinates: where lines are fitted. With intrinsics these are ideal
// (undistorted) pixels of the same K, where straight edges are straight;
// without, raw pixels.
#pragma once

#include "poscom/detect/detector.h"

#include <Eigen/Core>
#include <optional>

namespace poscom {

/// Fit coordinates -> raw (distorted) image pixels. Where a lens model's
/// inverse does not converge (far outside its calibrated field) the fit
/// position is returned: the locator's reprojection checks reject it.
inline Eigen::Vector2d fit_to_raw(const DetectorOptions &o,
                                  const Eigen::Vector2d &fit) {
  if (!o.camera && o.lens)
    return o.lens->fit_to_raw(fit).value_or(fit);
  if (!o.camera || !o.camera->has_distortion())
    return fit;
  const Eigen::Matrix3d &K = o.camera->K;
  const double y = (fit.y() - K(1, 2)) / K(1, 1);
  const double x = (fit.x() - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return o.camera->normalized_to_ideal_pixel(o.camera->distort({x, y}));
}

/// Raw (distorted) image pixels -> fit coordinates; nullopt where the lens
/// model cannot undistort the point.
inline std::optional<Eigen::Vector2d> raw_to_fit(const DetectorOptions &o,
                                                 const Eigen::Vector2d &raw) {
  if (!o.camera) {
    if (!o.lens)
      return raw;
    return o.lens->raw_to_fit(raw);
  }
  const auto xn = o.camera->pixel_to_normalized(raw);
  if (!xn)
    return std::nullopt;
  return o.camera->normalized_to_ideal_pixel(*xn);
}

/// Whether fit coordinates are the raw pixels (no lens correction).
inline bool fit_is_raw(const DetectorOptions &o) {
  return !o.lens && !(o.camera && o.camera->has_distortion());
}

} // namespace poscom
