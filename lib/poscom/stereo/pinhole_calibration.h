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

/// One camera of the pinhole model for camera_fit and the report: theta =
/// fx fy cx cy k1 k2 p1 p2 k3 rvec(3) tvec(3), camera from world.
CameraFunction pinhole_camera_function(int width, int height);
/// theta of pinhole_camera_function() from OpenCV's K, D (4 or 5
/// coefficients), camera-from-world rotation matrix R and translation t.
Eigen::VectorXd pack_pinhole_theta(const cv::Mat &K, const cv::Mat &D,
                                   const cv::Mat &R, const cv::Mat &t);
/// PinholeCamera from OpenCV's K and D (5 coefficients, CV_64F).
PinholeCamera pinhole_camera_from_cv(const cv::Mat &K, const cv::Mat &D,
                                     int width, int height);

} // namespace poscom
