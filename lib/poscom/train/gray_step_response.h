// Camera response from a gray-step chart: patches of known reflectance
// (printed gray levels through the printer response) and the values a
// camera gave for them -> value = black + (white - black) * reflectance^gamma
// (the renderer's and CONVENTIONS.md's model).
#pragma once

#include "poscom/detect/detector.h"

#include <opencv2/core.hpp>
#include <vector>

namespace poscom {

struct GrayStepFit {
  CameraResponse response; // gamma, black_level_dn, white_level_dn
  /// RMS of the fit over the patches (DN).
  double rms_dn = 0;
  int steps = 0;
};

/// Least squares over gamma in [0.2, 3] (for each gamma the black and
/// white levels are linear). Throws poscom::Error with fewer than 3 patches,
/// reflectances outside (0, 1] or values that do not rise with reflectance.
GrayStepFit fit_gray_steps(const std::vector<double> &reflectance,
                           const std::vector<double> &values_dn);

/// Mean value of each of `steps` equal cells along the longer side of
/// `rect` (the central half of each cell, away from the patch borders).
/// Throws poscom::Error "steps rect ...: ..." when the rect leaves the image.
std::vector<double> measure_gray_steps(const cv::Mat &image,
                                       const cv::Rect &rect, int steps);

} // namespace poscom
