// load_stereo_calibration / save_stereo_calibration: dispatch by the form of
// the path (a comma list: foreign_calibration.h), the extension and the
// `model` key.
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_model.h"
#include "poscom/stereo/file_storage_fields.h"
#include "poscom/stereo/file_storage_open.h"
#include "poscom/stereo/foreign_calibration.h"
#include "poscom/stereo/pinhole_model.h"
#include "poscom/stereo/stereo_model.h"

#include <algorithm>
#include <fstream>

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

constexpr const char *kSigmaKey = "calibration_sigma_mm";

// A FileStorage file, or Kalibr's camchain.yaml (plain YAML, or with an
// OpenCV header and `cam0`).
std::shared_ptr<const StereoModel> read_model(const cv::FileStorage &fs,
                                              const std::string &path);
double read_calibration_sigma(const cv::FileStorage &fs,
                              const std::string &path);

std::shared_ptr<const StereoModel> load_file_storage(const std::string &path) {
  if (is_kalibr_camchain(path))
    return load_kalibr_camchain(path);
  if (is_camera_info(path))
    throw Error(path + ": camera_matrix: a ROS camera_info holds one camera; "
                       "give the left and the right camera's files as "
                       "left.yaml,right.yaml");
  const cv::FileStorage fs = detail::open_file_storage(path);
  std::shared_ptr<const StereoModel> model;
  detail::with_read_errors(path, [&] {
    const bool kalibr =
        !detail::has_key(fs, "model") && detail::has_key(fs, "cam0");
    model = kalibr ? read_kalibr_camchain(fs, path) : read_model(fs, path);
  });
  return model;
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
    if (!detail::has_key(fs, "R") && !detail::has_key(fs, "T"))
      throw Error(path +
                  ": R: missing; OpenCV's stereo_calib writes R and T "
                  "to extrinsics.yml: give both files, " +
                  path + ",extrinsics.yml");
  } else {
    throw Error(path + ": model: missing (expected pinhole or dlt)");
  }
  std::shared_ptr<StereoModel> m;
  if (model == "pinhole")
    m = std::make_shared<PinholeStereoModel>(read_pinhole_stereo(fs, path),
                                             path);
  else if (model == "dlt")
    m = std::make_shared<DltStereoModel>(read_dlt_stereo(fs, path), path);
  else
    throw Error(path + ": model: '" + model + "' is not pinhole or dlt");
  m->set_calibration_sigma_mm(read_calibration_sigma(fs, path));
  return m;
}

// Optional. A poor calibration predicts metres (1.6 m on one of the tests'
// 60-point sets): written and read as it is, so poses show it; 10 m is a
// corrupt file.
double read_calibration_sigma(const cv::FileStorage &fs,
                              const std::string &path) {
  if (!detail::has_key(fs, kSigmaKey))
    return 0.0;
  const cv::FileNode n = fs[kSigmaKey];
  const double s = n.isReal() || n.isInt() ? double(n) : -1.0;
  if (!(s >= 0.0 && s <= 10000.0))
    throw Error(path + ": " + kSigmaKey + ": expected mm in [0, 10000]");
  return s;
}

} // namespace

std::shared_ptr<const StereoModel>
load_stereo_calibration(const std::string &path) {
  if (is_calibration_list(path))
    return load_calibration_list(path);
  const std::string ext = extension(path);
  if (ext == "txt")
    return std::make_shared<DltStereoModel>(
        parse_thesis_coefficients(detail::read_text_file(path), path), path);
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
  if (model.calibration_sigma_mm() > 0)
    fs << kSigmaKey << model.calibration_sigma_mm();
}

} // namespace poscom
