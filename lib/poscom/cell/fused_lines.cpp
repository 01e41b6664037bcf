#include "poscom/cell/fused_lines.h"

#include "poscom/core/json_lines_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace poscom {

using json = nlohmann::ordered_json;

namespace {

double r4(double v) { return std::round(v * 1e4) / 1e4; }

json offsets_json(const std::vector<RigOffset> &offsets) {
  json out = json::array();
  for (const RigOffset &o : offsets)
    out.push_back({{"rig", o.rig},
                   {"offset_mm", r4(o.position_mm)},
                   {"offset_deg", r4(o.rotation_deg)},
                   {"disagrees", o.disagrees}});
  return out;
}

json fused_json(const FusedFrame &frame, const std::string &name) {
  LineStamp stamp;
  stamp.frame = frame.frame;
  stamp.capture_utc_ns = frame.capture_utc_ns;
  FramePoses poses;
  poses.reference = frame.reference;
  poses.rig = name;
  for (const FusedTarget &t : frame.targets)
    poses.targets.push_back(t.pose);
  // The pose line's own writer, so that a fused line reads as any other;
  // the fusion's fields are added to it.
  json j = poses_json(stamp, poses);
  for (size_t i = 0; i < frame.targets.size(); ++i) {
    const FusedTarget &t = frame.targets[i];
    json &o = j["targets"][i];
    o["rigs"] = t.rigs;
    if (!t.left_out.empty())
      o["left_out"] = t.left_out;
    if (!t.offsets.empty())
      o["offsets"] = offsets_json(t.offsets);
    o["consistent"] = t.consistent;
  }
  j["rigs"] = frame.rigs;
  j["wait_ms"] = r4(frame.wait_ms);
  if (frame.timed_out)
    j["timed_out"] = true;
  return j;
}

} // namespace

std::string fused_json_line(const FusedFrame &frame, const std::string &name) {
  return fused_json(frame, name).dump();
}

std::vector<std::pair<int, std::string>>
fused_target_lines(const FusedFrame &frame, const std::string &name) {
  json j = fused_json(frame, name);
  const json targets = std::move(j["targets"]);
  std::vector<std::pair<int, std::string>> out;
  for (size_t k = 0; k < targets.size(); ++k) {
    j["targets"] = json::array({targets[k]});
    out.emplace_back(frame.targets[k].pose.id, j.dump());
  }
  return out;
}

std::string rig_state_json(const RigState &s) {
  json j = {{"rig", s.rig},
            {"state", s.flagged ? "disagrees" : "agrees"},
            {"lines", s.lines}};
  if (s.target_id >= 0) {
    j["target"] = s.target_id;
    j["offset_mm"] = r4(s.offset_mm);
    j["offset_deg"] = r4(s.offset_deg);
  }
  return j.dump();
}

} // namespace poscom
