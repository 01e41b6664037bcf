#include "cli_args.h"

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
    throw UsageError(arg_ + ": needs a value (see --help)");
  return argv_[++i_];
}

void ArgReader::unknown() const {
  throw UsageError(arg_ + ": unknown option (see --help)");
}

namespace {

constexpr size_t kWidth = 79;      // help lines fit an 80-column terminal
constexpr size_t kHelpColumn = 24; // where option help starts

// `text` word-wrapped to kWidth, every line after `first_indent` starting
// with `indent` spaces; explicit newlines are kept.
std::string wrap(const std::string &text, size_t first_column, size_t indent) {
  std::string out;
  size_t column = first_column;
  std::istringstream lines(text);
  std::string line;
  bool first_line = true;
  while (std::getline(lines, line)) {
    if (!first_line) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
    }
    first_line = false;
    std::istringstream words(line);
    std::string word;
    bool first_word = true;
    while (words >> word) {
      if (!first_word && column + 1 + word.size() > kWidth) {
        out += "\n" + std::string(indent, ' ');
        column = indent;
      } else if (!first_word) {
        out += ' ';
        ++column;
      }
      out += word;
      column += word.size();
      first_word = false;
    }
  }
  return out;
}

std::string option_line(const std::string &names, const std::string &help) {
  std::string out = "  " + names;
  if (out.size() + 2 > kHelpColumn) {
    out += "\n" + std::string(kHelpColumn, ' ');
  } else {
    out += std::string(kHelpColumn - out.size(), ' ');
  }
  return out + wrap(help, kHelpColumn, kHelpColumn) + "\n";
}

std::string paragraphs(const std::string &text) {
  std::string out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = text.find("\n\n", start);
    const std::string p =
        text.substr(start, end == std::string::npos ? end : end - start);
    out += wrap(p, 0, 0) + "\n";
    if (end == std::string::npos)
      break;
    out += "\n";
    start = end + 2;
  }
  return out;
}

const char *kExitCodes =
    "0 done; 1 a file or its data could not be used (the message names the "
    "file); 2 a usage error (one line naming the option or argument).";

} // namespace

std::string format_help(const ToolInfo &info,
                        const std::vector<Option> &options) {
  std::string out =
      wrap("Usage: " + info.name + " " + info.synopsis, 0, 7) + "\n\n";
  out += paragraphs(info.description);
  out += "\nOptions:\n";
  for (const Option &o : options)
    out +=
        option_line(o.value.empty() ? o.name : o.name + " " + o.value, o.help);
  out += option_line("-h, --help", "show this text and exit");
  out += "\nExample:\n";
  std::istringstream ex(info.example);
  std::string line;
  while (std::getline(ex, line))
    out += "  " + line + "\n";
  out += "\nExit codes:\n  " +
         wrap(info.exit_codes.empty() ? kExitCodes : info.exit_codes, 2, 2) +
         "\n";
  return out;
}

bool parse_command_line(
    int argc, char **argv, const ToolInfo &info,
    const std::vector<Option> &options,
    const std::function<void(const std::string &)> &positional) {
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      std::fputs(format_help(info, options).c_str(), stdout);
      return false;
    }
    const Option *found = nullptr;
    for (const Option &o : options)
      if (args.is(o.name.c_str()))
        found = &o;
    if (found)
      found->apply(args);
    else if (args.is_option())
      args.unknown();
    else if (positional)
      positional(args.arg());
    else
      throw UsageError("'" + args.arg() +
                       "': unexpected argument (see --help)");
  }
  return true;
}

int run_tool(const char *tool, const std::function<int()> &body) {
  try {
    return body();
  } catch (const UsageError &e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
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
