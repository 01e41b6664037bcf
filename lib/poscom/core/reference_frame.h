// The frame poses are expressed in, by name (CONVENTIONS.md "Frames"): one
// parse and one format for the Locator, the world map, the elements and the
// JSON lines.
//   ""             automatic (a request only: the Locator chooses)
//   "left-camera"  the left camera's optical frame
//   "model"        the stereo model's own frame (a request only)
//   "world"        the cell frame; a world map may give it another name
//   "target:<id>"  the frame of target <id>; a request may say just "<id>"
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace poscom {

enum class FrameKind { kAutomatic, kLeftCamera, kModel, kWorld, kTarget };

struct ReferenceFrame {
  FrameKind kind = FrameKind::kAutomatic;
  /// The target of a kTarget frame.
  int target_id = -1;
  /// The name of a kWorld frame ("world", or a world map's frame name).
  std::string world_name = "world";

  static ReferenceFrame left_camera() { return {FrameKind::kLeftCamera}; }
  static ReferenceFrame world(std::string name = "world") {
    return {FrameKind::kWorld, -1, std::move(name)};
  }
  static ReferenceFrame target(int id) { return {FrameKind::kTarget, id}; }
};

/// A requested frame: "", "left-camera", "model", "world", "target:<id>" or
/// "<id>" (id 0..1000000). Throws poscom::Error naming the text otherwise.
ReferenceFrame parse_reference_frame(const std::string &text);

/// A published frame name (FramePoses::reference, the pose meta's): as
/// parse_reference_frame, except that any other non-empty name is a world
/// frame named by a world map; nullopt for "", "model" and a bad target id.
std::optional<ReferenceFrame>
published_reference_frame(const std::string &name);

/// The name: "", "left-camera", "model", the world name or "target:<id>".
std::string to_string(const ReferenceFrame &frame);

bool operator==(const ReferenceFrame &a, const ReferenceFrame &b);
inline bool operator!=(const ReferenceFrame &a, const ReferenceFrame &b) {
  return !(a == b);
}

} // namespace poscom
