// Camera response: raw pixel values -> linear intensity (full scale 1), so
// that brightness ratios are lighting-invariant (thesis 4.2: gamma 0.45
// cameras; docs/camera-response.md).
#pragma once

#include "poscom/detect/detector.h"

#include <vector>

namespace poscom {

/// Table of linear intensity for every value 0..max_value. Values at or
/// below the black level map to 0; above the white level to 1.
std::vector<float> make_linear_lut(const CameraResponse &response,
                                   int max_value);

/// Throws poscom::Error("detector options: response.<field>: ...") for a
/// non-positive gamma or a white level not above the black level.
void check_camera_response(const CameraResponse &response);

} // namespace poscom
