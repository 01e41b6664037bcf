#include "poscom/core/cli_args.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>

namespace poscom {

double parse_double_arg(const std::string &option, const std::string &value) {
  char *end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != 0 || !std::isfinite(v))
    throw UsageError(option + ": '" + value + "' is not a number");
  return v;
}

int parse_int_arg(const std::string &option, const std::string &value, int lo,
                  int hi) {
  char *end = nullptr;
  errno = 0;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != 0 || errno == ERANGE || v < INT_MIN ||
      v > INT_MAX)
    throw UsageError(option + ": '" + value + "' is not an integer");
  if (v < lo || v > hi)
    throw UsageError(option + ": " + value + " is out of range (" +
                     std::to_string(lo) + ".." + std::to_string(hi) + ")");
  return int(v);
}

std::vector<double> parse_double_list(const std::string &option,
                                      const std::string &value, size_t count) {
  std::vector<double> out;
  std::stringstream ss(value);
  std::string item;
  while (std::getline(ss, item, ','))
    out.push_back(parse_double_arg(option, item));
  if (!value.empty() && value.back() == ',') // getline drops a last empty item
    out.push_back(parse_double_arg(option, ""));
  if (count ? out.size() != count : out.empty())
    throw UsageError(option + ": expected " +
                     (count ? std::to_string(count) : std::string("some")) +
                     " comma-separated numbers, got '" + value + "'");
  return out;
}

bool ArgReader::next() {
  if (i_ + 1 >= argc_)
    return false;
  arg_ = argv_[++i_];
  return true;
}

std::string ArgReader::value() {
  if (i_ + 1 >= argc_)
    throw UsageError(arg_ + ": needs a value");
  return argv_[++i_];
}

void ArgReader::unknown() const {
  throw UsageError(arg_ + ": unknown option (see --help)");
}

int run_tool(const char *tool, const std::function<int()> &body,
             const char *usage) {
  try {
    return body();
  } catch (const UsageError &e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    if (usage)
      std::fputs(usage, stderr);
    return kExitUsage;
  } catch (const std::exception &e) {
    // Error carries file and field already; anything else is unexpected.
    std::fprintf(
        stderr, "%s: %s%s\n", tool,
        dynamic_cast<const Error *>(&e) ? "" : "unexpected error: ", e.what());
    return kExitFailure;
  }
}

} // namespace poscom
