// Stereo calibration of the pinhole model from non-coplanar correspondences
// (OpenCV calib3d): K from a linear DLT of each camera (RQ), then
// cv::calibrateCamera with CALIB_USE_INTRINSIC_GUESS (k1 k2 p1 p2 k3), then
// cv::stereoCalibrate refining everything jointly. The calibration world
// becomes `world_from_left`.
#pragma once

#include "poscom/stereo/calibration_report.h"
#include "poscom/stereo/correspondences.h"
#include "poscom/stereo/pinhole_model.h"

namespace poscom {

struct PinholeCalibration {
  PinholeStereo params;
  CalibrationReport report;
};

/// Needs >= 12 non-coplanar points. Throws poscom::Error naming `source`.
PinholeCalibration
calibrate_pinhole(const std::vector<Correspondence> &c,
                  const CalibrationOptions &opts,
                  const std::string &source = "correspondences");

} // namespace poscom
