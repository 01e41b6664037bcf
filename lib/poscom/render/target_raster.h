// Draws one target card into a reflectance image with an exact box filter:
// each boundary pixel's 4 corners are mapped to the target plane and the
// covered fraction of card and stripes is measured by polygon clipping.
#pragma once

#include "poscom/render/scene.h"

#include <opencv2/core.hpp>

namespace poscom {

/// Composite `target` as seen by `camera` over `reflectance` (CV_32FC1).
/// `depth` (CV_32FC1, +inf where empty) holds the camera-z of pixels that a
/// card covers completely; a farther card does not draw there. Draw cards
/// far to near so partly covered edge pixels blend over what is behind.
/// `supersampling` is the samples per pixel edge for a texture.
void rasterize_target(const RenderTarget &target, const RenderCamera &camera,
                      int supersampling, cv::Mat &reflectance, cv::Mat &depth,
                      RenderStats &stats);

/// Camera-z (mm) of the target centre, for ordering far to near.
double target_depth_mm(const RenderTarget &target, const RenderCamera &camera);

} // namespace poscom
