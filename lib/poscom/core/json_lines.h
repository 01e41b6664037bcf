// JSON-lines form of detections and poses (docs/json-lines.md): one
// object per frame, one line each. Shared by the tools and the GStreamer
// elements so that there is one writer of the contract.
#pragma once

#include "poscom/core/detection.h"
#include "poscom/core/pose.h"

#include <cstdint>
#include <string>

namespace poscom {

/// `view` is "left" or "right"; pts_ns < 0 writes null.
std::string detections_json_line(int64_t frame, int64_t pts_ns,
                                 const std::string &view,
                                 const ViewDetections &dets);

std::string poses_json_line(int64_t frame, int64_t pts_ns,
                            const FramePoses &poses);

} // namespace poscom
