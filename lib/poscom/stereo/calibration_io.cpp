// load_stereo_calibration / save_stereo_calibration: dispatch by extension
// and by the `model` key.
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_model.h"
#include "poscom/stereo/file_storage_fields.h"
#include "poscom/stereo/pinhole_model.h"
#include "poscom/stereo/stereo_model.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace poscom {

namespace {

std::string extension(const std::string &path) {
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos)
    return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e;
}

std::string read_text(const std::string &path) {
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

std::shared_ptr<const StereoModel> read_model(const cv::FileStorage &fs,
                                              const std::string &path);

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
void check_yaml_markers(const std::string &text, const std::string &path) {
  std::istringstream in(text);
  std::string line;
  int text_before = 0; // first line of text before the first marker
  bool seen_marker = false, seen_field = false;
  for (int n = 1; std::getline(in, line); ++n) {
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

std::shared_ptr<const StereoModel> load_file_storage(const std::string &path) {
  // read_text: a clear error for a missing file before OpenCV's.
  const std::string text = read_text(path);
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
    check_yaml_markers(text, path);
  cv::FileStorage fs;
  try {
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
  try {
    // fs[key] asserts on a file whose top level is not a map of fields,
    // e.g. a bare scalar (found by fuzz_calibration).
    if (!fs.root().isMap())
      throw Error(path + ": not a calibration: the top level is not a map "
                         "of fields");
    return read_model(fs, path);
  } catch (const cv::Exception &e) { // any other OpenCV read assertion
    throw Error(path + ": not a readable calibration (" + std::string(e.err) +
                ")");
  }
}

std::shared_ptr<const StereoModel> read_model(const cv::FileStorage &fs,
                                              const std::string &path) {
  std::string model;
  if (detail::has_key(fs, "model")) {
    if (!fs["model"].isString())
      throw Error(path + ": model: not a string");
    model = static_cast<std::string>(fs["model"]);
  } else if (detail::has_key(fs, "K1") || detail::has_key(fs, "M1")) {
    model = "pinhole";
  } else {
    throw Error(path + ": model: missing (expected pinhole or dlt)");
  }
  if (model == "pinhole")
    return std::make_shared<PinholeStereoModel>(read_pinhole_stereo(fs, path),
                                                path);
  if (model == "dlt")
    return std::make_shared<DltStereoModel>(read_dlt_stereo(fs, path), path);
  throw Error(path + ": model: '" + model + "' is not pinhole or dlt");
}

} // namespace

std::shared_ptr<const StereoModel>
load_stereo_calibration(const std::string &path) {
  const std::string ext = extension(path);
  if (ext == "txt")
    return std::make_shared<DltStereoModel>(
        parse_thesis_coefficients(read_text(path), path), path);
  if (ext == "yml" || ext == "yaml" || ext == "json" || ext == "xml")
    return load_file_storage(path);
  throw Error(path + ": extension: expected .yml, .yaml, .json or .txt");
}

void save_stereo_calibration(const StereoModel &model,
                             const std::string &path) {
  const std::string ext = extension(path);
  const auto *dlt = dynamic_cast<const DltStereoModel *>(&model);
  const auto *pin = dynamic_cast<const PinholeStereoModel *>(&model);
  if (ext == "txt") {
    if (!dlt)
      throw Error(path + ": model: only dlt can be written as thesis text");
    std::ofstream out(path);
    out << thesis_coefficients_text(dlt->params());
    if (!out)
      throw Error(path + ": cannot write file");
    return;
  }
  if (ext != "yml" && ext != "yaml" && ext != "json" && ext != "xml")
    throw Error(path + ": extension: expected .yml, .yaml, .json or .txt");
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception &) {
  }
  if (!fs.isOpened())
    throw Error(path + ": cannot write file");
  if (dlt)
    write_dlt_stereo(fs, dlt->params());
  else if (pin)
    write_pinhole_stereo(fs, pin->params());
  else
    throw Error(path + ": model: unknown model type " + model.model_name());
}

} // namespace poscom
