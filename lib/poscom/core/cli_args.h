// Command-line parsing shared by the tools: one loop style, option values
// checked where they are read, and one exit-code rule for all of them:
//   0 done, 1 a file or its data could not be used (the message names the
//   file and the field), 2 a usage error (the message names the option).
// std::stod/stoi throw std::invalid_argument with the bare message "stod",
// which tells the user nothing; these name the option and the value.
#pragma once

#include "poscom/core/error.h"

#include <climits>
#include <functional>
#include <string>
#include <vector>

namespace poscom {

/// A mistake on the command line: unknown option, missing or bad value.
class UsageError : public Error {
public:
  using Error::Error;
};

constexpr int kExitFailure = 1; ///< a file or its data
constexpr int kExitUsage = 2;   ///< the command line

/// A finite number; throws UsageError("<option>: '<value>' is not a number").
double parse_double_arg(const std::string &option, const std::string &value);
/// An integer in [lo, hi]; throws UsageError naming option, value and range.
int parse_int_arg(const std::string &option, const std::string &value,
                  int lo = INT_MIN, int hi = INT_MAX);
/// "a,b,c": finite numbers; exactly `count` of them unless count is 0.
std::vector<double> parse_double_list(const std::string &option,
                                      const std::string &value,
                                      size_t count = 0);

/// Walks argv once: `--option VALUE`, flags and plain arguments.
///   ArgReader args(argc, argv);
///   while (args.next())
///     if (args.is("--gamma")) gamma = args.number();
///     else if (args.is_option()) args.unknown();
///     else images.push_back(args.arg());
class ArgReader {
public:
  ArgReader(int argc, char **argv) : argc_(argc), argv_(argv) {}
  /// Moves to the next argument; false when there is none.
  bool next();
  const std::string &arg() const { return arg_; }
  bool is(const char *name) const { return arg_ == name; }
  bool is_help() const { return arg_ == "-h" || arg_ == "--help"; }
  /// Starts with '-' (a lone "-" is a plain argument).
  bool is_option() const { return arg_.size() > 1 && arg_[0] == '-'; }
  /// The value after the current option; UsageError when there is none.
  std::string value();
  double number() { return parse_double_arg(arg_, value()); }
  int integer(int lo = INT_MIN, int hi = INT_MAX) {
    return parse_int_arg(arg_, value(), lo, hi);
  }
  std::vector<double> numbers(size_t count = 0) {
    return parse_double_list(arg_, value(), count);
  }
  /// Throws UsageError("<arg>: unknown option (see --help)").
  [[noreturn]] void unknown() const;

private:
  int argc_;
  char **argv_;
  int i_ = 0;
  std::string arg_;
};

/// Runs a tool's body and turns what it throws into the exit code above,
/// with "<tool>: <message>" on stderr (then `usage`, if given, after a
/// usage error).
int run_tool(const char *tool, const std::function<int()> &body,
             const char *usage = nullptr);

} // namespace poscom
