// Light and sensor: lighting gain and gradient, shadows, defocus blur, the
// camera response, shot and read noise, quantisation.
#pragma once

#include "poscom/render/scene.h"

#include <opencv2/core.hpp>

namespace poscom {

/// Linear intensity from reflectance (CV_32FC1): lighting gain x gradient x
/// shadows, then the Gaussian defocus blur. Throws poscom::Error on bad
/// conditions.
cv::Mat expose(const cv::Mat &reflectance, const RenderConditions &c, int view);

/// Output pixels (CV_8UC1 or CV_16UC1) from linear intensity: response
/// value = black + (white - black) * linear^gamma, then shot noise (variance
/// (value - black) / electrons_per_dn) and read noise in output DN, seeded by
/// (seed, view), rounded and clipped.
cv::Mat sensor_output(const cv::Mat &linear, const RenderConditions &c,
                      int view);

/// Throws poscom::Error("conditions: <field>: <problem>") on a bad value.
void validate_conditions(const RenderConditions &c);

} // namespace poscom
