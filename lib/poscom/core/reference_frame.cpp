#include "poscom/core/reference_frame.h"

#include "poscom/core/error.h"

namespace poscom {

namespace {

constexpr const char *kTargetPrefix = "target:";
constexpr long kMaxTargetId = 1000000;

bool all_digits(const std::string &s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

// "<id>" of "target:<id>" or a bare "<id>"; -1 when `text` is neither.
int target_id(const std::string &text) {
  const std::string digits =
      text.rfind(kTargetPrefix, 0) == 0
          ? text.substr(std::char_traits<char>::length(kTargetPrefix))
          : text;
  if (!all_digits(digits)) {
    if (digits.size() != text.size())
      throw Error("reference '" + text + "': bad target id");
    return -1;
  }
  // At most 7 digits: no overflow before the range check.
  if (digits.size() > 7 || std::stol(digits) > kMaxTargetId)
    throw Error("reference '" + text + "': target id out of range");
  return int(std::stol(digits));
}

std::optional<ReferenceFrame> named_frame(const std::string &text) {
  if (text == "left-camera")
    return ReferenceFrame::left_camera();
  if (text == "world")
    return ReferenceFrame::world();
  if (text == "model")
    return ReferenceFrame{FrameKind::kModel};
  const int id = target_id(text);
  if (id >= 0)
    return ReferenceFrame::target(id);
  return std::nullopt;
}

} // namespace

ReferenceFrame parse_reference_frame(const std::string &text) {
  if (text.empty())
    return {};
  if (const auto f = named_frame(text))
    return *f;
  throw Error("reference '" + text +
              "': expected left-camera, world, model or a target id");
}

std::optional<ReferenceFrame>
published_reference_frame(const std::string &name) {
  if (name.empty() || name == "model")
    return std::nullopt;
  try {
    if (const auto f = named_frame(name))
      return f;
  } catch (const Error &) {
    return std::nullopt;
  }
  return ReferenceFrame::world(name);
}

std::string to_string(const ReferenceFrame &frame) {
  switch (frame.kind) {
  case FrameKind::kAutomatic:
    return "";
  case FrameKind::kLeftCamera:
    return "left-camera";
  case FrameKind::kModel:
    return "model";
  case FrameKind::kWorld:
    return frame.world_name;
  case FrameKind::kTarget:
    return kTargetPrefix + std::to_string(frame.target_id);
  }
  return "";
}

bool operator==(const ReferenceFrame &a, const ReferenceFrame &b) {
  return to_string(a) == to_string(b) && a.kind == b.kind;
}

} // namespace poscom
