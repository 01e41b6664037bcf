// Reading pose lines back (docs/json-lines.md, "Poses"): the other half of
// json_lines.h, for programs that consume what a rig publishes (poscom-fuse,
// the hand-eye station files). Unknown fields are ignored, as the contract
// asks of every reader; a field that is there must be right.
#pragma once

#include "poscom/core/json_lines.h"
#include "poscom/core/pose.h"

#include <cstdint>
#include <string>

namespace poscom {

struct PoseLine {
  /// frame, pts_ns and capture_utc_ns (-1 when null); source is not read.
  LineStamp stamp;
  /// reference, rig, targets (pose, vertices, angle, rms, reprojection,
  /// symmetry, covariance when present) and world_from_left.
  FramePoses poses;
};

/// "2026-12-16T15:04:05.123Z" -> ns since 1970-01-01 UTC; -1 when the text
/// is not an ISO-8601 UTC time of that form.
int64_t parse_utc_iso8601_ns(const std::string &text);

/// Parse one pose line. Throws poscom::Error naming `where` and the field
/// when the line is not JSON, is a detection line, or has a field of the
/// wrong type, a non-finite number or a rotation that is not one.
PoseLine parse_pose_line(const std::string &line, const std::string &where);

} // namespace poscom
