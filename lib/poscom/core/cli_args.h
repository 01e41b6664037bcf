// Number options of the command-line tools: std::stod/stoi throw
// std::invalid_argument with the bare message "stod", which tells the user
// nothing; these name the option and the value instead.
#pragma once

#include "poscom/core/error.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <string>

namespace poscom {

/// A finite number; throws Error("<option>: '<value>' is not a number").
inline double parse_double_arg(const std::string &option,
                               const std::string &value) {
  char *end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != 0 || !std::isfinite(v))
    throw Error(option + ": '" + value + "' is not a number");
  return v;
}

/// An integer that fits an int; throws Error naming option and value.
inline int parse_int_arg(const std::string &option, const std::string &value) {
  char *end = nullptr;
  errno = 0;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != 0 || errno == ERANGE || v < INT_MIN ||
      v > INT_MAX)
    throw Error(option + ": '" + value + "' is not an integer");
  return int(v);
}

} // namespace poscom
