// poscom-detect: one detection JSON line per image (docs/json-lines.md).
// Usage, options and exit codes: the table in kInfo / options() below
// (poscom-detect --help prints it).
#include "cli_args.h"
#include "image_io.h"
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/core/json_lines.h"
#include "poscom/detect/auto_response.h"
#include "poscom/detect/camera_response.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/response_file.h"
#include "poscom/stereo/pinhole_model.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-detect", "[options] IMAGE...",
    "Finds the two-stripe targets in each image and prints one detection "
    "JSON line per image to stdout (docs/json-lines.md): \"frame\" is the "
    "number in the image's file name (left_0007.png: 7), else the image's "
    "index among the arguments (from 0); \"view\" is --view; \"source\" the "
    "file name; \"pts_ns\" and \"capture_utc\" are null. Errors go to "
    "stderr; an image that cannot be used is reported and the others are "
    "still processed.",
    "poscom-detect --view right --calibration calib.yml right_0007.png",
    "0 done; 1 the catalog, the calibration or any image could not be used "
    "(the message names the file); 2 a usage error, checked before any file "
    "is read (one line naming the option)."};

struct Args {
  std::string catalog, calibration, view = "left", response_file;
  DetectorOptions options;
  bool auto_response = true;
  int calibrated_width = 0, calibrated_height = 0; // 0: no calibration
  std::string size_from_image; // the image that gave the size, if it did
  std::vector<std::string> images;
};

std::vector<Option> options(Args &a) {
  return {
      {"--catalog", "FILE",
       "target catalog, JSON (default: the thesis's seven targets)",
       [&](ArgReader &r) { a.catalog = r.value(); }},
      {"--view", "left|right",
       "the camera the images come from: written in each line and picks the "
       "camera of --calibration (default: left)",
       [&](ArgReader &r) {
         a.view = r.value();
         if (a.view != "left" && a.view != "right")
           throw UsageError("--view: '" + a.view + "' is not left or right");
       }},
      {"--calibration", "FILE",
       "stereo calibration, pinhole or dlt (docs/calibration-files.md; "
       "other tools' files as one comma-separated list); the --view "
       "camera's intrinsics undistort the edges, as poscomdetect's "
       "calibration property does, and the images must have the calibrated "
       "size (the first image's when the file gives none; default: none, "
       "edges in raw pixels)",
       [&](ArgReader &r) { a.calibration = r.value(); }},
      {"--response", "auto|fixed",
       "camera response: auto estimates it from the targets over the images "
       "in order (a target is named once two ids in view fix it; the "
       "estimate goes to stderr), fixed takes --gamma --black --white "
       "(default: auto; any of those three selects fixed)",
       [&](ArgReader &r) { a.auto_response = r.choice("auto", "fixed"); }},
      {"--response-file", "FILE",
       "camera response from a file (poscom-train --response-out; selects "
       "--response fixed; its values replace --gamma --black --white)",
       [&](ArgReader &r) {
         a.response_file = r.value();
         a.auto_response = false;
       }},
      {"--gamma", "G",
       "camera gamma: 0.45 for a camera in video mode, 1 a linear camera "
       "(selects --response fixed; default 1)",
       [&](ArgReader &r) {
         a.options.response.gamma = r.number();
         a.auto_response = false;
       }},
      {"--black", "DN",
       "black level in DN (selects --response fixed; "
       "default 0)",
       [&](ArgReader &r) {
         a.options.response.black_level_dn = r.number();
         a.auto_response = false;
       }},
      {"--white", "DN",
       "white level in DN (selects --response fixed; default: full scale, "
       "255 or 65535)",
       [&](ArgReader &r) {
         a.options.response.white_level_dn = r.number();
         a.auto_response = false;
       }},
  };
}

// The last run of digits in the file name (not the folder), e.g.
// "run3/left_0007.png" -> 7; -1 when there is none or it is too long.
int64_t frame_of_name(const std::string &path) {
  const size_t slash = path.find_last_of('/');
  const std::string name =
      slash == std::string::npos ? path : path.substr(slash + 1);
  size_t end = name.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(name[end - 1])))
    --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1])))
    --begin;
  if (begin == end || end - begin > 18)
    return -1;
  return std::stoll(name.substr(begin, end - begin));
}

void use_calibration(Args &a) {
  const auto model = load_stereo_calibration(a.calibration);
  const int view = a.view == "right" ? 1 : 0;
  // Pinhole: the detector's inline distortion; any other model (the thesis
  // DLT) through its lens correction.
  if (const auto *pin = dynamic_cast<const PinholeStereoModel *>(model.get()))
    a.options.camera = pin->camera(view);
  else
    a.options.lens = edge_lens(model, view);
  a.calibrated_width = model->image_width();
  a.calibrated_height = model->image_height();
}

// A calibration whose file gives no size (OpenCV's stereo_calib files)
// takes the first image's; the later ones must have it too.
void check_size(const cv::Mat &img, const std::string &path, Args &a) {
  if (!a.calibration.empty() && a.calibrated_width == 0) {
    a.calibrated_width = img.cols;
    a.calibrated_height = img.rows;
    a.size_from_image = path;
  }
  if (a.calibrated_width > 0 &&
      (img.cols != a.calibrated_width || img.rows != a.calibrated_height))
    throw Error(path + ": image size " + std::to_string(img.cols) + "x" +
                std::to_string(img.rows) + " differs from " +
                (a.size_from_image.empty()
                     ? a.calibration + "'s "
                     : "the first image's (" + a.size_from_image +
                           "; the calibration gives no size) ") +
                std::to_string(a.calibrated_width) + "x" +
                std::to_string(a.calibrated_height));
}

int run(int argc, char **argv) {
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a),
                          [&](const auto &s) { a.images.push_back(s); }))
    return 0;
  if (a.images.empty())
    throw UsageError("no IMAGE given (see --help)");
  try { // the values of --gamma, --black, --white
    check_camera_response(a.options.response);
  } catch (const Error &e) {
    throw UsageError(e.what());
  }
  const Catalog catalog =
      a.catalog.empty() ? Catalog::thesis_default() : load_catalog(a.catalog);
  if (!a.response_file.empty())
    a.options.response = load_response_file(a.response_file).response;
  if (!a.calibration.empty())
    use_calibration(a);
  const Detector fixed(catalog, a.options);
  AutoResponseDetector automatic(catalog, a.options);
  double said_gamma = 0, said_black = -1;
  bool said_curved = false; // the curved-edges hint is given once
  int failures = 0;
  for (size_t k = 0; k < a.images.size(); ++k) {
    const std::string &path = a.images[k];
    try {
      const cv::Mat img = load_gray_image(path);
      check_size(img, path, a);
      LineStamp stamp;
      const int64_t named = frame_of_name(path);
      stamp.frame = named >= 0 ? named : static_cast<int64_t>(k);
      stamp.source = {path};
      DetectorStats st;
      const ViewDetections dets =
          a.auto_response ? automatic.detect(img, &st) : fixed.detect(img, &st);
      if (st.saturated_targets > 0)
        std::cerr << "poscom-detect: " << path << ": " << st.saturated_targets
                  << " target(s) saturated: lower exposure or gain\n";
      if (st.dim_targets > 0)
        std::cerr << "poscom-detect: " << path << ": " << st.dim_targets
                  << " target(s) dim: more light or exposure helps\n";
      if (st.curved_targets > 0 && !said_curved) {
        said_curved = true;
        std::cerr << "poscom-detect: " << path << ": " << st.curved_targets
                  << " target(s) with edges the lens bends, corrected per "
                     "target; --calibration corrects the lens exactly\n";
      }
      std::cout << detections_json_line(stamp, a.view, dets) << "\n";
      const ResponseTracker &t = automatic.tracker();
      if (a.auto_response && t.established() &&
          (std::abs(t.current().gamma - said_gamma) >= 0.01 ||
           std::abs(t.current().black_level_dn - said_black) >= 1)) {
        said_gamma = t.current().gamma;
        said_black = t.current().black_level_dn;
        char line[96];
        std::snprintf(line, sizeof line,
                      "camera response gamma %.3f, black level %.1f DN",
                      said_gamma, said_black);
        std::cerr << "poscom-detect: " << path << ": " << line << "\n";
      }
    } catch (const Error &e) { // names the file; go on with the next one
      std::cerr << "poscom-detect: " << e.what() << "\n";
      ++failures;
    } catch (const std::exception &e) { // e.g. OpenCV on an odd file
      std::cerr << "poscom-detect: " << path << ": " << e.what() << "\n";
      ++failures;
    }
  }
  std::cout.flush();
  return failures ? kExitFailure : 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-detect", [&] { return run(argc, argv); });
}
