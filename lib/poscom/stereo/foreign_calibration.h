// Stereo calibrations as other tools write them, read into the pinhole model
// (docs/calibration-files.md, "Files of other tools"):
//   - OpenCV's stereo_calib sample, "intrinsics.yml,extrinsics.yml" (M1 D1
//     M2 D2; R T R1 R2 P1 P2 Q): no image size, the stream gives it;
//   - two ROS camera_info files, "left.yaml,right.yaml": R and T from their
//     rectification and projection matrices (metres, as ROS has them), or
//     "left.yaml,right.yaml,extrinsics.yml" with R and T in the third file;
//   - Kalibr's camchain.yaml (cam0, cam1; pinhole, radtan; metres).
// Errors are poscom::Error("<file>: <field>: <problem>") naming the file of
// the list that holds the field.
#pragma once

#include "poscom/stereo/stereo_model.h"

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace poscom {

/// True when `spec` is a comma-separated list of files (and not itself the
/// name of an existing file).
bool is_calibration_list(const std::string &spec);
/// One of the list forms above; the model's source() is `spec`.
std::shared_ptr<const StereoModel>
load_calibration_list(const std::string &spec);

/// True when `path` is a plain YAML file (no OpenCV header) with a
/// top-level `cam0:` (Kalibr's camchain.yaml).
bool is_kalibr_camchain(const std::string &path);
std::shared_ptr<const StereoModel>
load_kalibr_camchain(const std::string &path);
/// True when `path` is a plain YAML file with a top-level `camera_matrix:`
/// (one ROS camera_info: half of a list form).
bool is_camera_info(const std::string &path);
/// The same from an already open file (a camchain given an OpenCV header).
std::shared_ptr<const StereoModel>
read_kalibr_camchain(const cv::FileStorage &fs, const std::string &path);

} // namespace poscom
