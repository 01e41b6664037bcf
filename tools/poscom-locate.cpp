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
#include "poscom/stereo/pose_continuity.h"
#include "poscom/stereo/world_map.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-locate", "--calibration FILE [options] LEFT RIGHT [LEFT RIGHT...]",
    "Detects the targets in each stereo pair of images, matches them by id, "
    "triangulates their vertices and fits each target's 6-DoF pose; prints "
    "one pose JSON line per pair to stdout (docs/json-lines.md, \"Poses\"; "
    "\"source\" names both images, \"pts_ns\" and \"capture_utc\" are "
    "null). The pairs are a sequence: the camera response estimate and the "
    "half-turn labelling of each target (--continuity) carry from one pair "
    "to the next. The counts of targets found, located and rejected (by "
    "reason) go to stderr, a line per pair.",
    "poscom-locate --calibration cell/calib.yml --reference world \\\n"
    "    cell/left_0000.png cell/right_0000.png",
    "0 every pair located (or found nothing to locate); 1 the calibration, "
    "a catalog or an image could not be used (the message names the file; "
    "the other pairs are still done); 2 a usage error, checked before any "
    "file is read."};

struct Args {
  std::string calibration, catalog, world_map, reference, handeye;
  std::string response_file, rig;
  bool auto_response = true, continuity = true;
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
       [&](ArgReader &r) { a.auto_response = r.choice("auto", "fixed"); }},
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
      {"--continuity", "on|off",
       "keep each target's half-turn labelling from one pair to the next "
       "(its \"symmetry\" says \"continued:<rule>\"), so a turning target's "
       "rotation changes smoothly; off applies the fixed rule to every pair "
       "(default: on)",
       [&](ArgReader &r) { a.continuity = r.choice("on", "off"); }},
      {"--rig", "NAME",
       "the rig's name in every line (\"rig\"; letters, digits, '-', '_', "
       "'.'), as poscomlocate rig= (default: none, null)",
       [&](ArgReader &r) {
         a.rig = r.value();
         if (const std::string why = rig_name_problem(a.rig); !why.empty())
           throw UsageError("--rig: " + why);
       }},
      {"--frame", "N",
       "\"frame\" of the first pair's line, >= 0; the next pairs count up "
       "(default: 0)",
       [&](ArgReader &r) { a.frame = r.integer(0); }},
  };
}

// The detector of one camera over the sequence. response=auto: the
// estimate is kept from pair to pair, so a target alone is named once an
// earlier pair showed two ids; changes of the estimate go to stderr.
class ViewDetector {
public:
  ViewDetector(const Catalog &catalog, const DetectorOptions &o, bool automatic)
      : fixed_(catalog, o) {
    if (automatic)
      auto_ = std::make_unique<AutoResponseDetector>(catalog, o);
  }

  ViewDetections detect(const cv::Mat &img, const std::string &path) {
    if (!auto_)
      return fixed_.detect(img);
    ViewDetections d = auto_->detect(img);
    const ResponseTracker &t = auto_->tracker();
    if (t.established() &&
        (std::abs(t.current().gamma - said_gamma_) >= 0.01 ||
         std::abs(t.current().black_level_dn - said_black_) >= 1)) {
      said_gamma_ = t.current().gamma;
      said_black_ = t.current().black_level_dn;
      std::fprintf(stderr,
                   "poscom-locate: %s: camera response gamma %.3f, black "
                   "level %.1f DN\n",
                   path.c_str(), said_gamma_, said_black_);
    } else if (!t.established() && !d.unidentified.empty()) {
      std::fprintf(stderr,
                   "poscom-locate: %s: %zu target(s) unidentified: fewer "
                   "than two ids in view fix no camera response (give "
                   "--gamma or --response-file)\n",
                   path.c_str(), d.unidentified.size());
    }
    return d;
  }

private:
  Detector fixed_;
  std::unique_ptr<AutoResponseDetector> auto_;
  double said_gamma_ = 0, said_black_ = -1;
};

Args parse(int argc, char **argv, bool &help) {
  Args a;
  help = !parse_command_line(argc, argv, kInfo, options(a),
                             [&](const auto &f) { a.images.push_back(f); });
  if (!help &&
      (a.calibration.empty() || a.images.empty() || a.images.size() % 2 != 0))
    throw UsageError("need --calibration FILE and two images LEFT RIGHT "
                     "per pair (see --help)");
  if (!help && (a.reference == "base") != !a.handeye.empty())
    throw UsageError("--reference base and --handeye RESULT.json go together");
  return a;
}

// Everything one run uses for all its pairs.
struct Session {
  std::shared_ptr<const StereoModel> model;
  std::vector<std::unique_ptr<ViewDetector>> views;
  std::unique_ptr<Locator> locator;
  std::unique_ptr<PoseContinuity> continuity;
};

Session open_session(const Args &a) {
  CameraResponse response;
  response.gamma = a.gamma;
  if (!a.response_file.empty())
    response = load_response_file(a.response_file).response;
  Session s;
  s.model = load_stereo_calibration(a.calibration);
  const Catalog catalog =
      a.catalog.empty() ? Catalog::thesis_default() : load_catalog(a.catalog);
  const auto *pin = dynamic_cast<const PinholeStereoModel *>(s.model.get());
  for (int v = 0; v < 2; ++v) {
    DetectorOptions o;
    o.response = response;
    // Edges are straight only in undistorted coordinates: pinhole inline,
    // any other model (the thesis DLT) through its lens correction.
    if (pin)
      o.camera = pin->camera(v);
    else
      o.lens = edge_lens(s.model, v);
    s.views.push_back(
        std::make_unique<ViewDetector>(catalog, o, a.auto_response));
  }
  LocatorOptions lo;
  lo.reference = a.reference;
  if (!a.handeye.empty()) // located in the result's rig frame, then moved
    locate_in_base(lo, load_handeye_result(a.handeye), a.handeye);
  if (!a.world_map.empty())
    lo.world_map = load_world_map(a.world_map);
  s.locator = std::make_unique<Locator>(s.model, catalog, lo);
  if (a.continuity)
    s.continuity = std::make_unique<PoseContinuity>(catalog);
  return s;
}

// A calibration whose file gives no size takes the left image's.
void check_sizes(const StereoModel &model, const cv::Mat (&img)[2],
                 const std::string (&path)[2]) {
  const int width =
      model.image_size_known() ? model.image_width() : img[0].cols;
  const int height =
      model.image_size_known() ? model.image_height() : img[0].rows;
  for (int v = 0; v < 2; ++v)
    if (img[v].cols != width || img[v].rows != height)
      throw Error(path[v] + ": image size " + std::to_string(img[v].cols) +
                  "x" + std::to_string(img[v].rows) + " differs from " +
                  (model.image_size_known()
                       ? "the calibration's "
                       : "the left image's (the calibration gives none) ") +
                  std::to_string(width) + "x" + std::to_string(height));
}

void print_counts(const ViewDetections (&det)[2], const LocateStats &st) {
  std::fprintf(stderr,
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
               st.rejected(LocateRejection::kReprojection),
               st.match.unmatched_left, st.match.unmatched_right,
               st.reference_problem.empty() ? "" : "; ",
               st.reference_problem.c_str());
}

// One pair: its pose line on stdout, its counts on stderr.
void locate_pair(const Args &a, Session &s, size_t k) {
  const std::string path[2] = {a.images[2 * k], a.images[2 * k + 1]};
  const cv::Mat img[2] = {load_gray_image(path[0]), load_gray_image(path[1])};
  check_sizes(*s.model, img, path);
  ViewDetections det[2];
  for (int v = 0; v < 2; ++v)
    det[v] = s.views[v]->detect(img[v], path[v]);
  LocateStats st;
  FramePoses poses = s.locator->locate(det[0], det[1], &st);
  if (s.continuity)
    s.continuity->apply(poses);
  poses.rig = a.rig;
  LineStamp stamp;
  stamp.frame = a.frame + long(k);
  stamp.source = {path[0], path[1]};
  std::cout << poses_json_line(stamp, poses) << "\n";
  print_counts(det, st);
}

int run(int argc, char **argv) {
  bool help = false;
  const Args a = parse(argc, argv, help);
  if (help)
    return 0;
  Session s = open_session(a);
  int failures = 0;
  for (size_t k = 0; k < a.images.size() / 2; ++k) {
    try {
      locate_pair(a, s, k);
    } catch (const Error &e) { // names the file; go on with the next pair
      std::fprintf(stderr, "poscom-locate: %s\n", e.what());
      ++failures;
    }
  }
  std::cout.flush();
  return failures ? kExitFailure : 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-locate", [&] { return run(argc, argv); });
}
