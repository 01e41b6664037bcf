// poscom-detect [--catalog FILE] [--gamma G] [--black DN] [--white DN]
//               IMAGE...
// Finds two-stripe targets in each image and prints one detection JSON line
// per image (DESIGN.md contract: frame = index of the image, pts_ns = null,
// view = "left"). Errors go to stderr; the exit code is 2 if any image or
// option could not be used.
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/core/image_io.h"
#include "poscom/core/json_lines.h"
#include "poscom/detect/detector.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace {

void usage() {
  std::cerr << "usage: poscom-detect [--catalog FILE] [--gamma G] "
               "[--black DN] [--white DN] IMAGE...\n";
}

double number_arg(const std::string &flag, const char *text) {
  char *end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0')
    throw poscom::Error(flag + ": not a number: " + text);
  return v;
}

} // namespace

int main(int argc, char **argv) {
  std::vector<std::string> images;
  std::string catalog_path;
  poscom::DetectorOptions options;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const bool has_value = i + 1 < argc;
      if (a == "-h" || a == "--help") {
        usage();
        return 0;
      } else if (a == "--catalog" && has_value) {
        catalog_path = argv[++i];
      } else if (a == "--gamma" && has_value) {
        options.response.gamma = number_arg(a, argv[++i]);
      } else if (a == "--black" && has_value) {
        options.response.black_level_dn = number_arg(a, argv[++i]);
      } else if (a == "--white" && has_value) {
        options.response.white_level_dn = number_arg(a, argv[++i]);
      } else if (!a.empty() && a[0] == '-') {
        throw poscom::Error(a + ": unknown option or missing value");
      } else {
        images.push_back(a);
      }
    }
    if (images.empty()) {
      usage();
      return 2;
    }
    const poscom::Catalog catalog = catalog_path.empty()
                                        ? poscom::Catalog::thesis_default()
                                        : poscom::load_catalog(catalog_path);
    const poscom::Detector detector(catalog, options);
    int failures = 0;
    for (size_t k = 0; k < images.size(); ++k) {
      try {
        const cv::Mat img = poscom::load_gray_image(images[k]);
        const poscom::ViewDetections d = detector.detect(img);
        std::cout << poscom::detections_json_line(static_cast<int64_t>(k), -1,
                                                  "left", d)
                  << "\n";
      } catch (const poscom::Error &e) {
        std::cerr << "poscom-detect: " << e.what() << "\n";
        ++failures;
      }
    }
    std::cout.flush();
    return failures ? 2 : 0;
  } catch (const poscom::Error &e) {
    std::cerr << "poscom-detect: " << e.what() << "\n";
    return 2;
  }
}
