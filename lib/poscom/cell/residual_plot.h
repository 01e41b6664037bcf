// A picture of a hand-eye solve's per-station residuals: position (mm) and
// rotation (deg) bars, used stations grey, flagged ones red, half-turned
// ones marked; the dashed line is the rms of the used stations.
#pragma once

#include "poscom/cell/handeye_solver.h"

#include <opencv2/core.hpp>

namespace poscom {

cv::Mat plot_station_residuals(const HandEyeResult &r);

} // namespace poscom
