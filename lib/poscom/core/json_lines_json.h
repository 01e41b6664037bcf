// The JSON objects behind json_lines.h, for writers inside the library that
// add fields to a pose line (cell/fused_lines) without dumping and parsing
// it again. Not for the elements or tools: they take the lines as text.
#pragma once

#include "poscom/core/json_lines.h"

#include <nlohmann/json.hpp>

namespace poscom {

/// The object poses_json_line() dumps (ordered: fields in contract order).
nlohmann::ordered_json poses_json(const LineStamp &stamp,
                                  const FramePoses &poses);

} // namespace poscom
