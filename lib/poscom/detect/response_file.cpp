#include "poscom/detect/response_file.h"

#include "poscom/core/error.h"
#include "poscom/detect/camera_response.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace poscom {

using nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string &source, const std::string &field,
                       const std::string &problem) {
  throw Error(source + ": " + field + ": " + problem);
}

double number(const json &doc, const char *field, const std::string &source,
              double lo, double hi) {
  const json &v = doc.at(field);
  if (!v.is_number())
    fail(source, field, "must be a number");
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi))
    fail(source, field,
         "must be in " + std::to_string(lo) + ".." + std::to_string(hi));
  return x;
}

} // namespace

ResponseFile parse_response_json(const std::string &text,
                                 const std::string &source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception &e) {
    throw Error(source + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object())
    throw Error(source + ": top level must be an object");
  if (!doc.contains("poscom_camera_response"))
    fail(source, "poscom_camera_response",
         "missing (expected 1; is this a camera response file from "
         "poscom-train --response-out?)");
  if (doc.at("poscom_camera_response") != 1)
    fail(source, "poscom_camera_response", "unsupported version (expected 1)");
  if (!doc.contains("gamma"))
    fail(source, "gamma", "missing");
  ResponseFile f;
  // 0.1..10 as the elements' gamma property; 65535 is the largest DN.
  f.response.gamma = number(doc, "gamma", source, 0.1, 10);
  if (doc.contains("black_level_dn"))
    f.response.black_level_dn = number(doc, "black_level_dn", source, 0, 65535);
  if (doc.contains("white_level_dn"))
    f.response.white_level_dn = number(doc, "white_level_dn", source, 0, 65535);
  if (f.response.white_level_dn != 0 &&
      f.response.white_level_dn <= f.response.black_level_dn)
    fail(source, "white_level_dn",
         "must be above black_level_dn (or 0 for full scale)");
  if (doc.contains("camera")) {
    if (!doc.at("camera").is_string())
      fail(source, "camera", "must be a string");
    f.camera = doc.at("camera").get<std::string>();
  }
  if (doc.contains("fit_rms_dn"))
    f.fit_rms_dn = number(doc, "fit_rms_dn", source, 0, 65535);
  if (doc.contains("fit_steps"))
    f.fit_steps = int(number(doc, "fit_steps", source, 0, 1e6));
  check_camera_response(f.response);
  return f;
}

ResponseFile load_response_file(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open camera response file");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_response_json(buf.str(), path);
}

std::string response_to_json(const ResponseFile &f) {
  json doc = {{"poscom_camera_response", 1},
              {"gamma", f.response.gamma},
              {"black_level_dn", f.response.black_level_dn},
              {"white_level_dn", f.response.white_level_dn}};
  if (!f.camera.empty())
    doc["camera"] = f.camera;
  if (f.fit_rms_dn)
    doc["fit_rms_dn"] = *f.fit_rms_dn;
  if (f.fit_steps)
    doc["fit_steps"] = *f.fit_steps;
  return doc.dump(2) + "\n";
}

void save_response_file(const ResponseFile &f, const std::string &path) {
  std::ofstream out(path);
  if (!out)
    throw Error(path + ": cannot write camera response file");
  out << response_to_json(f);
  if (!out)
    throw Error(path + ": write failed");
}

} // namespace poscom
