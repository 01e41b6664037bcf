// poscom-locate: one stereo pair of images -> one pose JSON line (docs/json-lines.md,
// "Poses").
//   poscom-locate --calibration FILE [--catalog FILE] [--world-map FILE]
//                 [--reference left-camera|world|model|target:ID] [--gamma G]
//                 [--frame N] LEFT RIGHT
// Counted rejection reasons go to stderr.
#include "poscom/core/catalog.h"
#include "poscom/core/cli_args.h"
#include "poscom/core/error.h"
#include "poscom/core/image_io.h"
#include "poscom/core/json_lines.h"
#include "poscom/detect/detector.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_model.h"
#include "poscom/stereo/world_map.h"

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const char *kUsage =
    "usage: poscom-locate --calibration FILE [--catalog FILE] "
    "[--world-map FILE] [--reference left-camera|world|model|target:ID] "
    "[--gamma G] [--frame N] LEFT RIGHT\n";

struct Args {
  std::string calibration, catalog, world_map, reference;
  double gamma = 1.0;
  long frame = 0;
  bool help = false;
  std::vector<std::string> images;
};

Args parse(int argc, char **argv) {
  Args a;
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      a.help = true;
      return a;
    } else if (args.is("--calibration")) {
      a.calibration = args.value();
    } else if (args.is("--catalog")) {
      a.catalog = args.value();
    } else if (args.is("--world-map")) {
      a.world_map = args.value();
    } else if (args.is("--reference")) {
      a.reference = args.value();
      const std::string &r = a.reference;
      if (r.rfind("target:", 0) == 0)
        parse_int_arg("--reference", r.substr(7), 0, 1000000);
      else if (r != "left-camera" && r != "world" && r != "model")
        throw UsageError("--reference: '" + r +
                         "' is not left-camera, world, model or target:ID");
    } else if (args.is("--gamma")) {
      a.gamma = args.number();
      if (!(a.gamma > 0))
        throw UsageError("--gamma: must be > 0");
    } else if (args.is("--frame")) {
      a.frame = args.integer(0);
    } else if (args.is_option()) {
      args.unknown();
    } else {
      a.images.push_back(args.arg());
    }
  }
  if (a.calibration.empty() || a.images.size() != 2)
    throw UsageError("need --calibration FILE and two images LEFT RIGHT");
  return a;
}

int run(int argc, char **argv) {
  {
    const Args a = parse(argc, argv);
    if (a.help) {
      std::fputs(kUsage, stderr);
      return 0;
    }
    const auto model = load_stereo_calibration(a.calibration);
    const Catalog catalog =
        a.catalog.empty() ? Catalog::thesis_default() : load_catalog(a.catalog);
    const auto *pin = dynamic_cast<const PinholeStereoModel *>(model.get());
    ViewDetections det[2];
    for (int v = 0; v < 2; ++v) {
      const cv::Mat img = load_gray_image(a.images[v]);
      if (img.cols != model->image_width() || img.rows != model->image_height())
        throw Error(a.images[v] + ": image size " + std::to_string(img.cols) +
                    "x" + std::to_string(img.rows) +
                    " differs from the calibration's " +
                    std::to_string(model->image_width()) + "x" +
                    std::to_string(model->image_height()));
      DetectorOptions o;
      o.response.gamma = a.gamma;
      if (pin) // edges are straight only in undistorted coordinates
        o.camera = pin->camera(v);
      det[v] = Detector(catalog, o).detect(img);
    }
    LocatorOptions lo;
    lo.reference = a.reference;
    if (!a.world_map.empty())
      lo.world_map = load_world_map(a.world_map);
    LocateStats st;
    const FramePoses poses =
        Locator(model, catalog, lo).locate(det[0], det[1], &st);
    std::cout << poses_json_line(a.frame, -1, poses) << "\n";
    std::fprintf(stderr,
                 "poscom-locate: %zu/%zu targets left/right, %d pairs, %d "
                 "located; rejected: unknown id %d, triangulation %d, rms %d, "
                 "reprojection %d; unmatched %d/%d%s%s\n",
                 det[0].targets.size(), det[1].targets.size(), st.match.pairs,
                 st.located, st.rejected(LocateRejection::kUnknownId),
                 st.rejected(LocateRejection::kTriangulation),
                 st.rejected(LocateRejection::kRms),
                 st.rejected(LocateRejection::kReprojection),
                 st.match.unmatched_left, st.match.unmatched_right,
                 st.reference_problem.empty() ? "" : "; ",
                 st.reference_problem.c_str());
    return 0;
  }
}

} // namespace

int main(int argc, char **argv) {
  return run_tool(
      "poscom-locate", [&] { return run(argc, argv); }, kUsage);
}
