#include "poscom/stereo/file_storage_open.h"

#include "poscom/core/error.h"

#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <vector>

namespace poscom::detail {

std::string read_text_file(const std::string &path) {
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw Error(path + ": cannot read file: is a folder");
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot read file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {

enum class FileStorageParser { none, yaml, json, xml };

// The parser cv::FileStorage reads `text` with: OpenCV 4.6 looks at the
// first bytes only, not at the extension ("%YAML", '{' or "<?xml" at offset
// 0; anything else, a byte order mark too, is "Input file is invalid").
FileStorageParser file_storage_parser(const std::string &text) {
  if (text.rfind("%YAML", 0) == 0)
    return FileStorageParser::yaml;
  if (text.rfind("{", 0) == 0)
    return FileStorageParser::json;
  if (text.rfind("<?xml", 0) == 0)
    return FileStorageParser::xml;
  return FileStorageParser::none;
}

// OpenCV 4.6's YAML parser never returns on some malformed files (found by
// fuzz_calibration): a first field that is indented (" s: 2", or after
// the marker as in "--- h: 1"), then a less indented line with "--"
// ("K1:--", "M--"). OpenCV writes "%YAML:1.0", then "---" alone on its
// line, then the fields from column 1: a file that differs in these ways
// is refused before OpenCV sees it.
void check_yaml_markers(const std::string &text, const std::string &path,
                        int line_offset = 0) {
  std::istringstream in(text);
  std::string line;
  int text_before = 0; // first line of text before the first marker
  bool seen_marker = false, seen_field = false;
  for (int n = 1 - line_offset; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    const bool marker = line.rfind("---", 0) == 0 || line.rfind("...", 0) == 0;
    if (!marker) {
      const bool field = first != std::string::npos && line[first] != '#' &&
                         line[first] != '%';
      if (field && !seen_field && first != 0)
        throw Error(path + ": line " + std::to_string(n) +
                    ": the first field must start at the line start");
      seen_field = seen_field || field;
      if (!seen_marker && field && text_before == 0)
        text_before = n;
      continue;
    }
    const auto rest = line.find_first_not_of(" \t\r", 3);
    if (rest != std::string::npos && line[rest] != '#')
      throw Error(path + ": line " + std::to_string(n) + ": '" +
                  line.substr(0, 3) +
                  "' (YAML document marker) must stand alone on its line");
    if (!seen_marker && text_before != 0)
      throw Error(path + ": line " + std::to_string(text_before) +
                  ": text before the '---' document marker");
    seen_marker = true;
  }
}

// OpenCV opens `text` (the contents of `path`, mended when `mended`) after
// the checks above; an unmended file is opened by name, as it always was.
cv::FileStorage open_checked(const std::string &text, const std::string &path,
                             int line_offset, bool mended) {
  // OpenCV parses up to a NUL byte in places and past it in others (one more
  // parser hang found by fuzz_calibration); a text format has none.
  const auto nul = text.find('\0');
  if (nul != std::string::npos)
    throw Error(path + ": not a text file (NUL byte at offset " +
                std::to_string(nul) + ")");
  // OpenCV picks its parser from the first bytes, not from the extension: a
  // ".json" file that starts with "%YAML" goes to the YAML parser, so the
  // YAML checks follow the content (found by fuzz_calibration).
  const FileStorageParser parser = file_storage_parser(text);
  if (parser == FileStorageParser::none)
    throw Error(path + ": not an OpenCV FileStorage file: it must start "
                       "with \"%YAML\" (YAML), '{' (JSON) or \"<?xml\" (XML)");
  if (parser == FileStorageParser::yaml)
    check_yaml_markers(text, path, line_offset);
  cv::FileStorage fs;
  try {
    if (mended)
      fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    else
      fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception &e) {
    throw Error(path + ": not a readable OpenCV FileStorage file (" +
                std::string(e.err) + ")");
  } catch (const std::exception &e) {
    // OpenCV 4.6's YAML parser also lets std::length_error out of some
    // malformed files (found by fuzz_calibration).
    throw Error(path + ": not a readable OpenCV FileStorage file (" +
                std::string(e.what()) + ")");
  }
  if (!fs.isOpened())
    throw Error(path + ": not a readable OpenCV FileStorage file");
  with_read_errors(path, [&] {
    // fs[key] asserts on a file whose top level is not a map of fields,
    // e.g. a bare scalar (found by fuzz_calibration).
    if (!fs.root().isMap())
      throw Error(path + ": not a calibration: the top level is not a map "
                         "of fields");
  });
  return fs;
}

size_t indent_of(const std::string &line) {
  const auto first = line.find_first_not_of(' ');
  return first == std::string::npos ? line.size() : first;
}

bool is_blank(const std::string &line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == '#';
}

bool starts_item(const std::string &line, size_t at) {
  return line.compare(at, 1, "-") == 0 &&
         (at + 1 == line.size() || line[at + 1] == ' ' || line[at + 1] == '\r');
}

// "key:" with nothing after the colon: a nested value follows.
bool opens_block(const std::string &line) {
  std::string s = line.substr(0, line.find(" #"));
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r'))
    s.pop_back();
  return !s.empty() && s.back() == ':' && !is_blank(s);
}

// PyYAML writes a list under a key at the key's own indentation
// ("T_cn_cnm1:" then "- [..]"); OpenCV needs it indented further, so such a
// run of lines moves two columns right. Lines keep their numbers.
std::string indent_compact_sequences(const std::string &text) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  std::string out;
  for (size_t n = 0; n < lines.size(); ++n) {
    out += lines[n] + "\n";
    if (!opens_block(lines[n]))
      continue;
    const size_t key_indent = indent_of(lines[n]);
    size_t next = n + 1;
    while (next < lines.size() && is_blank(lines[next]))
      out += lines[next++] + "\n";
    if (next >= lines.size() || indent_of(lines[next]) != key_indent ||
        !starts_item(lines[next], key_indent)) {
      n = next - 1;
      continue;
    }
    for (; next < lines.size(); ++next) {
      const std::string &l = lines[next];
      const size_t i = indent_of(l);
      if (!is_blank(l) &&
          (i < key_indent || (i == key_indent && !starts_item(l, key_indent))))
        break;
      out += (is_blank(l) ? "" : "  ") + l + "\n";
    }
    n = next - 1;
  }
  return out;
}

} // namespace

cv::FileStorage open_file_storage(const std::string &path) {
  // read_text_file: a clear error for a missing file before OpenCV's.
  return open_checked(read_text_file(path), path, 0, false);
}

cv::FileStorage open_plain_yaml(const std::string &path) {
  std::string text = read_text_file(path);
  const bool bom = text.rfind("\xEF\xBB\xBF", 0) == 0;
  if (bom)
    text.erase(0, 3);
  if (text.find('\0') == std::string::npos &&
      file_storage_parser(text) == FileStorageParser::none) {
    // OpenCV's header, and its "---" unless the file starts with its own.
    std::istringstream in(text);
    std::string first;
    while (std::getline(in, first) && is_blank(first)) {
    }
    const bool own_marker = first.rfind("---", 0) == 0;
    text = (own_marker ? "%YAML:1.0\n" : "%YAML:1.0\n---\n") +
           indent_compact_sequences(text);
    return open_checked(text, path, own_marker ? 1 : 2, true);
  }
  return open_checked(text, path, 0, bom);
}

void with_read_errors(const std::string &path,
                      const std::function<void()> &read) {
  try {
    read();
  } catch (const cv::Exception &e) { // any other OpenCV read assertion
    throw Error(path + ": not a readable calibration (" + std::string(e.err) +
                ")");
  }
}

} // namespace poscom::detail
