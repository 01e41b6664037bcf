// JSON-lines form of detections and poses (docs/json-lines.md): one
// object per frame, one line each. Shared by the tools and the GStreamer
// elements so that there is one writer of the contract.
//
// Every line starts with the same header, in this order:
//   "schema_version": 1, "frame", "pts_ns" (null when unknown),
//   "capture_utc" (ISO-8601 UTC with milliseconds, null when unknown),
//   "source" (the image file(s) a tool read, null when unknown).
#pragma once

#include "poscom/core/detection.h"
#include "poscom/core/pose.h"

#include <cstdint>
#include <string>
#include <vector>

namespace poscom {

/// Version of the line layout; raised when a field changes meaning or
/// goes away (new fields do not raise it).
constexpr int kJsonLinesSchemaVersion = 1;

/// Where and when a frame came from.
struct LineStamp {
  int64_t frame = 0;
  int64_t pts_ns = -1;         ///< stream time; < 0 writes null
  int64_t capture_utc_ns = -1; ///< ns since 1970-01-01 UTC; < 0 writes null
  /// Image file names; none: null; one: a string (a detection line); two:
  /// {"left": ..., "right": ...} (a pose line from a stereo pair).
  std::vector<std::string> source;
};

/// Why `rig` cannot name a rig, or "" when it can: 1-64 characters of
/// letters, digits, '-', '_' and '.', so that it is one MQTT topic level
/// (poscom/<rig>/poses) and a file-name part.
std::string rig_name_problem(const std::string &rig);

/// "2026-12-16T15:04:05.123Z" (truncated to the millisecond).
std::string utc_iso8601_ms(int64_t utc_ns);

/// `view` is "left" or "right".
std::string detections_json_line(const LineStamp &stamp,
                                 const std::string &view,
                                 const ViewDetections &dets);
std::string poses_json_line(const LineStamp &stamp, const FramePoses &poses);

/// Without capture time and source (both null); pts_ns < 0 writes null.
std::string detections_json_line(int64_t frame, int64_t pts_ns,
                                 const std::string &view,
                                 const ViewDetections &dets);
std::string poses_json_line(int64_t frame, int64_t pts_ns,
                            const FramePoses &poses);

} // namespace poscom
