// A camera response in a file of its own (docs/camera-response.md,
// "Response files"): what poscom-train's gray-step fit writes, and what
// poscomdetect (response-file) and the tools (--response-file) read.
#pragma once

#include "poscom/detect/detector.h"

#include <optional>
#include <string>

namespace poscom {

struct ResponseFile {
  CameraResponse response;
  /// Which camera it was measured on (a label; optional).
  std::string camera;
  /// How well the gray-step chart fitted (DN RMS) and over how many steps.
  std::optional<double> fit_rms_dn;
  std::optional<int> fit_steps;
};

/// Throws poscom::Error("<source>: <field>: <problem>") for anything that
/// is not a valid response: a missing or unknown version, gamma outside
/// 0.1..10, a negative black level, a white level not above it.
ResponseFile parse_response_json(const std::string &text,
                                 const std::string &source);
ResponseFile load_response_file(const std::string &path);

std::string response_to_json(const ResponseFile &file);
/// Throws poscom::Error naming the path when it cannot be written.
void save_response_file(const ResponseFile &file, const std::string &path);

} // namespace poscom
