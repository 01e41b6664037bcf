// poscom-locate: one stereo pair of images -> one pose JSON line
// (docs/json-lines.md, "Poses"). Usage, options and exit codes: kInfo /
// options() below (poscom-locate --help).
#include "cli_args.h"
#include "image_io.h"
#include "poscom/cell/handeye_result.h"
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/core/json_lines.h"
#include "poscom/detect/auto_response.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/response_file.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_model.h"
#include "poscom/stereo/world_map.h"

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-locate", "--calibration FILE [options] LEFT RIGHT",
    "Detects the targets in one stereo pair of images, matches them by id, "
    "triangulates their vertices and fits each target's 6-DoF pose; prints "
    "one pose JSON line to stdout (docs/json-lines.md, \"Poses\"; "
    "\"source\" names both images, \"pts_ns\" and \"capture_utc\" are "
    "null). The counts of targets found, located and rejected (by reason) "
    "go to stderr.",
    "poscom-locate --calibration cell/calib.yml --reference world \\\n"
    "    cell/left_0000.png cell/right_0000.png",
    ""};

struct Args {
  std::string calibration, catalog, world_map, reference, handeye;
  std::string response_file;
  bool auto_response = true;
  double gamma = 1.0;
  long frame = 0;
  std::vector<std::string> images;
};

void check_reference(const std::string &r) {
  if (r.rfind("target:", 0) == 0)
    parse_int_arg("--reference", r.substr(7), 0, 1000000);
  else if (r != "left-camera" && r != "world" && r != "model" && r != "base")
    throw UsageError("--reference: '" + r +
                     "' is not left-camera, world, model, target:ID or base");
}

std::vector<Option> options(Args &a) {
  return {
      {"--calibration", "FILE",
       "stereo calibration, DLT or pinhole (docs/calibration-files.md; "
       "required), or other tools' files as one comma-separated list, e.g. "
       "OpenCV's intrinsics.yml,extrinsics.yml; with a pinhole model the "
       "edges are undistorted before the line fit",
       [&](ArgReader &r) { a.calibration = r.value(); }},
      {"--catalog", "FILE",
       "target catalog, JSON (default: the thesis's seven targets)",
       [&](ArgReader &r) { a.catalog = r.value(); }},
      {"--world-map", "FILE",
       "fixed targets of the cell (JSON); when one is visible the rig is "
       "placed in the cell's world frame (default: none)",
       [&](ArgReader &r) { a.world_map = r.value(); }},
      {"--reference", "left-camera|world|model|target:ID|base",
       "frame the poses are given in; target:ID is relative to that target, "
       "base is the robot base frame of --handeye "
       "(default: world when the world map placed the rig or the "
       "calibration has world_from_left, else the model's frame)",
       [&](ArgReader &r) {
         a.reference = r.value();
         check_reference(a.reference);
       }},
      {"--handeye", "RESULT.json",
       "eye-to-hand result of poscom-handeye; with --reference base the "
       "poses come out in the robot base frame (default: none)",
       [&](ArgReader &r) { a.handeye = r.value(); }},
      {"--response", "auto|fixed",
       "camera response: auto estimates it from each image's own targets "
       "(two ids in view fix it; a target alone is reported unidentified, "
       "never located), fixed takes --gamma or --response-file (default: "
       "auto; either of those selects fixed)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         if (v != "auto" && v != "fixed")
           throw UsageError("--response: '" + v + "' is not auto or fixed");
         a.auto_response = v == "auto";
       }},
      {"--response-file", "FILE",
       "camera response of both cameras from a file (poscom-train "
       "--response-out; selects --response fixed)",
       [&](ArgReader &r) {
         a.response_file = r.value();
         a.auto_response = false;
       }},
      {"--gamma", "G",
       "camera gamma of both images: 0.45 for a camera in video mode, 1 "
       "linear (selects --response fixed; default 1)",
       [&](ArgReader &r) {
         a.gamma = r.number();
         if (!(a.gamma > 0))
           throw UsageError("--gamma: must be > 0");
         a.auto_response = false;
       }},
      {"--frame", "N", "\"frame\" written in the line, >= 0 (default: 0)",
       [&](ArgReader &r) { a.frame = r.integer(0); }},
  };
}

// One image with an unknown response: its own targets fix it (a fresh
// estimate per image; both views usually show the same ids). The estimate
// goes to stderr.
ViewDetections detect_auto(const Catalog &catalog, const DetectorOptions &o,
                           const cv::Mat &img, const std::string &path) {
  AutoResponseDetector det(catalog, o);
  ViewDetections d = det.detect(img);
  const ResponseTracker &t = det.tracker();
  if (t.established())
    std::fprintf(stderr,
                 "poscom-locate: %s: camera response gamma %.3f, black level "
                 "%.1f DN\n",
                 path.c_str(), t.current().gamma, t.current().black_level_dn);
  else if (!d.unidentified.empty())
    std::fprintf(stderr,
                 "poscom-locate: %s: %zu target(s) unidentified: fewer than "
                 "two ids in view fix no camera response (give --gamma or "
                 "--response-file)\n",
                 path.c_str(), d.unidentified.size());
  return d;
}

Args parse(int argc, char **argv, bool &help) {
  Args a;
  help = !parse_command_line(argc, argv, kInfo, options(a),
                             [&](const auto &f) { a.images.push_back(f); });
  if (!help && (a.calibration.empty() || a.images.size() != 2))
    throw UsageError("need --calibration FILE and two images LEFT RIGHT "
                     "(see --help)");
  if (!help && (a.reference == "base") != !a.handeye.empty())
    throw UsageError("--reference base and --handeye RESULT.json go together");
  return a;
}

int run(int argc, char **argv) {
  {
    bool help = false;
    const Args a = parse(argc, argv, help);
    if (help)
      return 0;
    CameraResponse response;
    response.gamma = a.gamma;
    if (!a.response_file.empty())
      response = load_response_file(a.response_file).response;
    const auto model = load_stereo_calibration(a.calibration);
    const Catalog catalog =
        a.catalog.empty() ? Catalog::thesis_default() : load_catalog(a.catalog);
    const auto *pin = dynamic_cast<const PinholeStereoModel *>(model.get());
    ViewDetections det[2];
    // A calibration whose file gives no size takes the left image's.
    int width = model->image_width(), height = model->image_height();
    for (int v = 0; v < 2; ++v) {
      const cv::Mat img = load_gray_image(a.images[v]);
      if (!model->image_size_known() && v == 0)
        width = img.cols, height = img.rows;
      if (img.cols != width || img.rows != height)
        throw Error(a.images[v] + ": image size " + std::to_string(img.cols) +
                    "x" + std::to_string(img.rows) + " differs from " +
                    (model->image_size_known()
                         ? "the calibration's "
                         : "the left image's (the calibration gives none) ") +
                    std::to_string(width) + "x" + std::to_string(height));
      DetectorOptions o;
      o.response = response;
      // Edges are straight only in undistorted coordinates: pinhole inline,
      // any other model (the thesis DLT) through its lens correction.
      if (pin)
        o.camera = pin->camera(v);
      else
        o.lens = edge_lens(model, v);
      det[v] = a.auto_response ? detect_auto(catalog, o, img, a.images[v])
                               : Detector(catalog, o).detect(img);
    }
    LocatorOptions lo;
    lo.reference = a.reference;
    HandEyeCalibration handeye;
    if (!a.handeye.empty()) { // located in the rig frame poscom-handeye had
      handeye = load_handeye_result(a.handeye);
      lo.reference = handeye.rig_frame;
    }
    if (!a.world_map.empty())
      lo.world_map = load_world_map(a.world_map);
    LocateStats st;
    FramePoses poses = Locator(model, catalog, lo).locate(det[0], det[1], &st);
    if (!a.handeye.empty())
      poses = poses_in_base(poses, handeye);
    LineStamp stamp;
    stamp.frame = a.frame;
    stamp.source = {a.images[0], a.images[1]};
    std::cout << poses_json_line(stamp, poses) << "\n";
    std::fprintf(
        stderr,
        "poscom-locate: %zu/%zu targets left/right (unidentified "
        "%zu/%zu, saturated %zu/%zu), %d pairs, %d "
        "located; rejected: unknown id %d, triangulation %d, rms %d, "
        "reprojection %d; unmatched %d/%d%s%s\n",
        det[0].targets.size(), det[1].targets.size(),
        det[0].unidentified.size(), det[1].unidentified.size(),
        det[0].saturated.size(), det[1].saturated.size(), st.match.pairs,
        st.located, st.rejected(LocateRejection::kUnknownId),
        st.rejected(LocateRejection::kTriangulation),
        st.rejected(LocateRejection::kRms),
        st.rejected(LocateRejection::kReprojection), st.match.unmatched_left,
        st.match.unmatched_right, st.reference_problem.empty() ? "" : "; ",
        st.reference_problem.c_str());
    return 0;
  }
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-locate", [&] { return run(argc, argv); });
}
