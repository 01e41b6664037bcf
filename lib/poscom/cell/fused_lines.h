// JSON form of fused poses and rig states (docs/fusion.md): a fused line is
// a pose line (docs/json-lines.md) whose rig is the fuser's name, each
// target with the rigs it came from, their offsets and whether they agree.
#pragma once

#include "poscom/cell/pose_fuser.h"

#include <string>
#include <utility>
#include <vector>

namespace poscom {

/// One line per fused instant; `name` is its "rig" (e.g. "fused").
std::string fused_json_line(const FusedFrame &frame, const std::string &name);

/// Per target of the instant, its id and the fused line with that target
/// alone: what the retained topic poscom/<name>/targets/<id> holds, as
/// poscompublish's per-target topics do for one rig.
std::vector<std::pair<int, std::string>>
fused_target_lines(const FusedFrame &frame, const std::string &name);

/// {"rig", "state": "disagrees" | "agrees", "target", "offset_mm",
///  "offset_deg", "lines"}: a rig's flag, as posted when it changes.
std::string rig_state_json(const RigState &state);

} // namespace poscom
