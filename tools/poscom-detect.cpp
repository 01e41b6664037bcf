// poscom-detect [--catalog FILE] [--gamma G] [--black DN] [--white DN]
//               IMAGE...
// Finds two-stripe targets in each image and prints one detection JSON line
// per image (docs/json-lines.md: frame = index of the image, pts_ns = null,
// view = "left"). Errors go to stderr. Exit code (poscom/core/cli_args.h):
// 2 for a bad option or value, checked before any file is read; 1 when the
// catalog or any image could not be used (the message names the file; the
// other images are still processed); 0 otherwise.
#include "poscom/core/catalog.h"
#include "poscom/core/cli_args.h"
#include "poscom/core/error.h"
#include "poscom/core/image_io.h"
#include "poscom/core/json_lines.h"
#include "poscom/detect/camera_response.h"
#include "poscom/detect/detector.h"

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const char *kUsage = "usage: poscom-detect [--catalog FILE] [--gamma G] "
                     "[--black DN] [--white DN] IMAGE...\n";

int run(int argc, char **argv) {
  std::vector<std::string> images;
  std::string catalog_path;
  DetectorOptions options;
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      std::fputs(kUsage, stderr);
      return 0;
    } else if (args.is("--catalog")) {
      catalog_path = args.value();
    } else if (args.is("--gamma")) {
      options.response.gamma = args.number();
    } else if (args.is("--black")) {
      options.response.black_level_dn = args.number();
    } else if (args.is("--white")) {
      options.response.white_level_dn = args.number();
    } else if (args.is_option()) {
      args.unknown();
    } else {
      images.push_back(args.arg());
    }
  }
  if (images.empty())
    throw UsageError("no IMAGE given");
  try { // the values of --gamma, --black, --white
    check_camera_response(options.response);
  } catch (const Error &e) {
    throw UsageError(e.what());
  }
  const Catalog catalog = catalog_path.empty() ? Catalog::thesis_default()
                                               : load_catalog(catalog_path);
  const Detector detector(catalog, options);
  int failures = 0;
  for (size_t k = 0; k < images.size(); ++k) {
    try {
      const cv::Mat img = load_gray_image(images[k]);
      const ViewDetections d = detector.detect(img);
      std::cout << detections_json_line(static_cast<int64_t>(k), -1, "left", d)
                << "\n";
    } catch (const Error &e) { // names the file; go on with the next one
      std::cerr << "poscom-detect: " << e.what() << "\n";
      ++failures;
    } catch (const std::exception &e) { // e.g. OpenCV on an odd file
      std::cerr << "poscom-detect: " << images[k] << ": " << e.what() << "\n";
      ++failures;
    }
  }
  std::cout.flush();
  return failures ? kExitFailure : 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool(
      "poscom-detect", [&] { return run(argc, argv); }, kUsage);
}
