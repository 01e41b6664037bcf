// Command-line parsing shared by the tools. Each tool describes itself in
// one table (ToolInfo + a list of Option); parse_command_line() walks argv
// by that table and --help is printed from the same table, so the help
// lists every option the tool accepts by construction.
//
// One exit-code rule for all tools:
//   0 done, 1 a file or its data could not be used (the message names the
//   file and the field), 2 a usage error (ONE line on stderr naming the
//   option or argument).
// std::stod/stoi throw std::invalid_argument with the bare message "stod",
// which tells the user nothing; these name the option and the value.
#pragma once

#include "poscom/core/error.h"

#include <climits>
#include <cstdio>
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

/// Walks argv once: `--option VALUE`, flags and plain arguments. The
/// tools use it through parse_command_line(); an Option's apply() reads
/// the option's value with value(), number(), integer() or numbers().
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
  /// The value as one of two words: true for `yes`, false for `no`;
  /// UsageError("<arg>: 'v' is not <yes> or <no>") otherwise.
  bool choice(const char *yes, const char *no) {
    const std::string v = value();
    if (v != yes && v != no)
      throw UsageError(arg_ + ": '" + v + "' is not " + yes + " or " + no);
    return v == yes;
  }
  /// Throws UsageError("<arg>: unknown option (see --help)").
  [[noreturn]] void unknown() const;

private:
  int argc_;
  char **argv_;
  int i_ = 0;
  std::string arg_;
};

/// One command-line option: its name, the name of its value (empty for a
/// flag), the help text (what it does, its unit and its default), and what
/// to do with it.
struct Option {
  std::string name;  ///< "--gamma"
  std::string value; ///< "G", "FILE"; empty: a flag without a value
  std::string help;  ///< one paragraph; wrapped by format_help()
  std::function<void(ArgReader &)> apply;
};

/// What --help says besides the options.
struct ToolInfo {
  std::string name;        ///< "poscom-detect"
  std::string synopsis;    ///< "[options] IMAGE..."
  std::string description; ///< what the tool does; paragraphs split by \n\n
  std::string example;     ///< one command line (or a few lines)
  /// Exit codes; empty: the shared rule above.
  std::string exit_codes;
};

/// The --help text: usage, description, every option (name, value, help),
/// -h/--help, the example and the exit codes.
std::string format_help(const ToolInfo &info,
                        const std::vector<Option> &options);

/// Walks argv by `options`. Known options run their apply() (the option's
/// value is read after its name is known, so "--bogus" as the last argument
/// is an unknown option, not a missing value); any other argument starting
/// with '-' throws UsageError naming it; plain arguments go to `positional`
/// (a UsageError naming the argument when it is null). -h or --help prints
/// format_help() to stdout and returns false; true otherwise.
bool parse_command_line(
    int argc, char **argv, const ToolInfo &info,
    const std::vector<Option> &options,
    const std::function<void(const std::string &)> &positional = nullptr);

/// Runs a tool's body and turns what it throws into the exit code above,
/// with one line "<tool>: <message>" on stderr.
int run_tool(const char *tool, const std::function<int()> &body);

} // namespace poscom
