// The reflectance behind the targets: a uniform mean, an optional
// photograph, procedural clutter and explicit polygons.
#pragma once

#include "poscom/render/scene.h"

#include <opencv2/core.hpp>

namespace poscom {

/// Background reflectance (CV_32FC1, size w x h) of view `view` into
/// `refl` (its buffer is reused when the size fits). Clutter is drawn from a
/// generator seeded by (seed, view), so it repeats. Throws poscom::Error
/// when the photograph cannot be read.
void background_reflectance(const RenderConditions &c, int view, int width,
                            int height, cv::Mat &refl);

/// Shapes of procedural clutter: rectangles, long stripes and edges (a large
/// rectangle with one side across the image), each of random reflectance.
std::vector<ImagePolygon> make_clutter(int count, int view, int width,
                                       int height, uint64_t seed);

} // namespace poscom
