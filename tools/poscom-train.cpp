// poscom-train: target brightness calibration from images (thesis 4.2,
// appendix A). Options apply to the images that follow them. Usage,
// options and exit codes: kInfo / options() below (poscom-train --help).
#include "cli_args.h"
#include "image_io.h"
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/response_file.h"
#include "poscom/train/brightness_training.h"
#include "poscom/train/gray_step_response.h"
#include "poscom/train/printer_response.h"
#include "poscom/train/seed_locate.h"
#include "progress.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-train", "[options] IMAGE... [--out CATALOG.json]",
    "Target brightness calibration from images (thesis 4.2, appendix A): "
    "finds the target in each image, measures the brightness ratio of its "
    "stripes with probes over its functional regions, and prints per "
    "target and camera the ratio's mean, spread and the tolerance that "
    "covers 99.9 % of the readings; --out writes the trained catalog.\n\n"
    "Options apply to the images after them, so one run can take several "
    "cameras, conditions and targets. Per image \"<file>: target N: k of n "
    "probes valid\" goes to stdout; the images done are shown on stderr "
    "when it is a terminal.",
    "poscom-train --camera cam1 --id 1 t1_*.png --id 4 t4_*.png \\\n"
    "    --out trained.json\n"
    "poscom-train --camera cam1 --steps-rect 100,80,900,120 chart.png \\\n"
    "    --response-out cam1-response.json",
    ""};

enum class Locate { kDetector, kSeed, kRect };

struct State {
  std::string camera = "camera", condition;
  std::optional<int> id;
  std::optional<Catalog> label_with;
  Locate locate = Locate::kDetector;
  Eigen::Vector2d seed = Eigen::Vector2d::Zero();
  cv::Rect rect;
  CameraResponse response;
  std::optional<cv::Rect> steps_rect;
  std::vector<double> steps_grays = {0, 32, 64, 96, 128, 160, 192, 224, 255};
  ProbeOptions probe;
};

std::string base_name(const std::string &path) {
  const auto s = path.find_last_of('/');
  return s == std::string::npos ? path : path.substr(s + 1);
}

ResponseFile fit_steps(const cv::Mat &img, const std::string &file, State &st) {
  const PrinterResponse printer = PrinterResponse::thesis_default();
  std::vector<double> rho;
  for (double g : st.steps_grays)
    rho.push_back(printer.ratio_for_gray(g));
  const auto values =
      measure_gray_steps(img, *st.steps_rect, static_cast<int>(rho.size()));
  const GrayStepFit fit = fit_gray_steps(rho, values);
  std::printf("%s: gray steps: gamma %.3f black %.1f DN white %.1f DN (rms "
              "%.2f DN over %d patches)\n",
              file.c_str(), fit.response.gamma, fit.response.black_level_dn,
              fit.response.white_level_dn, fit.rms_dn, fit.steps);
  if (std::abs(fit.response.gamma - 1) > 0.1 || fit.response.black_level_dn > 2)
    std::fprintf(stderr,
                 "poscom-train: warning: camera %s is not linear; "
                 "the fitted response is applied to the next images\n",
                 st.camera.c_str());
  st.response = fit.response;
  st.steps_rect.reset();
  ResponseFile f;
  f.response = fit.response;
  f.camera = st.camera;
  f.fit_rms_dn = fit.rms_dn;
  f.fit_steps = fit.steps;
  return f;
}

// Vertices of the targets in one image, each with its id.
std::vector<std::pair<int, TargetVertices>>
locate(const cv::Mat &img, const std::string &file, const State &st) {
  SeedLocateOptions so;
  so.response = st.response;
  if (st.locate != Locate::kDetector) {
    if (!st.id)
      throw Error(file + ": --seed / --rect need --id for the target");
    const auto v = st.locate == Locate::kSeed
                       ? locate_target_at_seed(img, st.seed, so)
                       : locate_target_in_rect(img, st.rect, so);
    return {{*st.id, v}};
  }
  CatalogEntry loose;
  loose.ratio = 0.5, loose.tolerance = 0.47;
  DetectorOptions dop;
  dop.response = st.response;
  const Detector det(Catalog({loose}, "loose catalog"), dop);
  const auto found = det.detect(img).targets;
  if (found.empty())
    throw Error(file + ": no target found (try --seed X,Y or --rect X,Y,W,H)");
  std::vector<std::pair<int, TargetVertices>> out;
  if (st.id) {
    if (found.size() != 1)
      throw Error(file + ": " + std::to_string(found.size()) +
                  " targets found for --id " + std::to_string(*st.id) +
                  " (use --rect, or --label-with a catalog)");
    return {{*st.id, found[0].vertices_px}};
  }
  if (!st.label_with)
    throw Error(file + ": which target is it? give --id N or --label-with");
  for (const auto &d : found) {
    const CatalogEntry *best = nullptr;
    for (const auto &e : st.label_with->entries())
      if (!best ||
          std::abs(e.ratio - d.ratio) < std::abs(best->ratio - d.ratio))
        best = &e;
    for (const auto &o : out)
      if (o.first == best->id)
        std::fprintf(stderr,
                     "poscom-train: warning: %s: two targets took id "
                     "%d: ratios do not match the --label-with catalog "
                     "(camera not linear? see --gamma, --black)\n",
                     file.c_str(), best->id);
    out.push_back({best->id, d.vertices_px});
  }
  return out;
}

void write_text(const std::string &path, const std::string &text) {
  std::ofstream out(path);
  if (!out || !(out << text))
    throw Error(path + ": cannot write");
}

struct Outputs {
  std::string out, csv, md, response_out;
  std::optional<Catalog> expect;
  /// Gray-step charts given, and the response of the last one fitted.
  int charts = 0;
  std::optional<ResponseFile> fitted;
};

// The option table of one walk over the arguments (see walk()).
std::vector<Option> options(State &st, Outputs &o, bool dry) {
  auto rect = [](ArgReader &args) {
    const auto v = args.numbers(4);
    if (v[2] < 1 || v[3] < 1)
      throw UsageError(args.arg() + ": width and height must be >= 1");
    return cv::Rect(int(v[0]), int(v[1]), int(v[2]), int(v[3]));
  };
  return {
      {"--camera", "NAME",
       "camera the next images come from (default: \"camera\")",
       [&](ArgReader &r) { st.camera = r.value(); }},
      {"--condition", "LABEL",
       "row label of the next images (default: the file name)",
       [&](ArgReader &r) { st.condition = r.value(); }},
      {"--id", "N", "the target in the next images is target N, 0..1000000",
       [&](ArgReader &r) { st.id = r.integer(0, 1000000); }},
      {"--label-with", "FILE",
       "name the targets found in the next images by the nearest ratio of "
       "this catalog (several targets per image)",
       [&, dry](ArgReader &r) {
         const std::string path = r.value();
         if (!dry)
           st.label_with = load_catalog(path);
       }},
      {"--seed", "X,Y",
       "locate the target by a point on one of its stripes, px (needs --id)",
       [&](ArgReader &r) {
         const auto v = r.numbers(2);
         st.locate = Locate::kSeed, st.seed = {v[0], v[1]};
       }},
      {"--rect", "X,Y,W,H",
       "locate the target inside this rectangle, px (needs --id)",
       [&, rect](ArgReader &r) {
         st.rect = rect(r);
         st.locate = Locate::kRect;
       }},
      {"--auto", "",
       "back to the detector with a loose catalog (ratios 0.03..0.97); the "
       "default",
       [&](ArgReader &) { st.locate = Locate::kDetector; }},
      {"--gamma", "G",
       "camera gamma of the next images, > 0: 0.45 for a camera in video "
       "mode (default: 1, linear)",
       [&](ArgReader &r) {
         st.response.gamma = r.number();
         if (!(st.response.gamma > 0))
           throw UsageError("--gamma: must be > 0");
       }},
      {"--black", "DN", "black level of the next images in DN (default: 0)",
       [&](ArgReader &r) { st.response.black_level_dn = r.number(); }},
      {"--white", "DN",
       "white level of the next images in DN (default: full scale)",
       [&](ArgReader &r) { st.response.white_level_dn = r.number(); }},
      {"--steps-rect", "X,Y,W,H",
       "the next image is a gray-step chart (poscom-target --gray-steps) in "
       "this rectangle, px: fit the camera response and use it from then on",
       [&, rect](ArgReader &r) { st.steps_rect = rect(r); }},
      {"--steps-grays", "G,G,...",
       "printed gray levels of the chart's patches (default: "
       "0,32,64,96,128,160,192,224,255)",
       [&](ArgReader &r) { st.steps_grays = r.numbers(); }},
      {"--probes", "N", "probes per functional region, 1..100000 (default: 16)",
       [&](ArgReader &r) {
         st.probe.probes_per_region = r.integer(1, 100000);
       }},
      {"--out", "FILE",
       "write the trained catalog (JSON: ratio, tolerance from the spread at "
       "99.9 %, ratio_stddev, min_gradient, camera)",
       [&](ArgReader &r) { o.out = r.value(); }},
      {"--response-out", "FILE",
       "write the camera response of the last gray-step chart "
       "(--steps-rect) as a response file, which poscomdetect "
       "response-file= and poscom-detect/poscom-locate --response-file read",
       [&](ArgReader &r) { o.response_out = r.value(); }},
      {"--csv", "FILE", "write the appendix A table (every probe) as CSV",
       [&](ArgReader &r) { o.csv = r.value(); }},
      {"--markdown", "FILE",
       "write the appendix A blocks and the table 4.3 summary in Markdown",
       [&](ArgReader &r) { o.md = r.value(); }},
      {"--expect", "FILE",
       "catalog the targets were printed for: check the camera's linearity "
       "against it",
       [&, dry](ArgReader &r) {
         const std::string path = r.value();
         if (!dry)
           o.expect = load_catalog(path);
       }},
  };
}

// Measures one image with the state the options before it set: a chart
// gives the camera response, any other image target measurements.
void measure(const std::string &file, State &st,
             std::vector<TargetMeasurement> &measurements, Outputs &o) {
  const cv::Mat img = load_gray_image(file);
  if (st.steps_rect) {
    o.fitted = fit_steps(img, file, st);
    return;
  }
  st.probe.response = st.response;
  for (const auto &[id, v] : locate(img, file, st)) {
    TargetMeasurement m;
    m.id = id, m.camera = st.camera;
    m.condition = st.condition.empty() ? base_name(file) : st.condition;
    m.probes = probe_target(img, v, st.probe, &m.stats);
    std::printf("%s: target %d: %d of %d probes valid\n", file.c_str(), id,
                m.stats.valid, m.stats.requested);
    measurements.push_back(m);
  }
}

// One walk over the arguments. With `dry` it only checks the options (so a
// usage error is reported before any file is read) and returns the number
// of images (-1 after --help); otherwise it loads the catalogs and measures
// the images in argument order, drawing `progress` (total: the images).
int walk(int argc, char **argv, bool dry,
         std::vector<TargetMeasurement> &measurements, Outputs &o,
         Progress *progress = nullptr) {
  State st;
  int images = 0;
  auto image = [&](const std::string &file) {
    if (dry) {
      if (st.steps_rect) {
        st.steps_rect.reset(); // this image is the chart
        ++o.charts;
      } else {
        ++images;
      }
      return;
    }
    const bool chart = bool(st.steps_rect);
    measure(file, st, measurements, o);
    if (progress && !chart)
      progress->update(++images);
  };
  if (!parse_command_line(argc, argv, kInfo, options(st, o, dry), image))
    return -1;
  return images;
}

int run(int argc, char **argv) {
  std::vector<TargetMeasurement> measurements;
  Outputs o;
  const int images = walk(argc, argv, true, measurements, o);
  if (images < 0)
    return 0;
  if (!o.response_out.empty() && o.charts == 0)
    throw UsageError("--response-out: needs a gray-step chart (--steps-rect "
                     "X,Y,W,H before its image)");
  if (images == 0 && o.charts == 0)
    throw UsageError("no images to measure (see --help)");
  {
    Progress progress("poscom-train", "images", images);
    walk(argc, argv, false, measurements, o, &progress);
  }
  if (!o.response_out.empty()) {
    save_response_file(*o.fitted, o.response_out);
    std::printf("wrote %s\n", o.response_out.c_str());
  }
  if (images == 0) // a chart alone: the response was all there was to do
    return 0;
  const std::string &out = o.out, &csv = o.csv, &md = o.md;
  const std::optional<Catalog> &expect = o.expect;
  if (measurements.empty())
    throw Error("no images measured (see --help)");
  const TrainingOptions topt;
  for (const auto &lc :
       check_linearity(measurements, expect ? &*expect : nullptr, topt))
    for (const auto &w : lc.warnings)
      std::fprintf(stderr, "poscom-train: warning: %s\n", w.c_str());
  std::printf(" id  camera      n  ratio   stddev  min     max     tol     "
              "min grad\n");
  for (const auto &t : summarize_by_camera(measurements, topt))
    std::printf("%3d  %-10s %3d  %.4f  %.4f  %.4f  %.4f  %.4f  %.1f\n", t.id,
                t.camera.c_str(), t.probes, t.ratio_mean, t.ratio_stddev,
                t.ratio_min, t.ratio_max, t.tolerance, t.gradient_min);
  if (!csv.empty())
    write_text(csv, measurements_csv(measurements));
  if (!md.empty())
    write_text(md, measurements_markdown(measurements, topt));
  if (!out.empty()) {
    save_catalog(trained_catalog(summarize_pooled(measurements, topt)), out);
    std::printf("wrote %s\n", out.c_str());
  }
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-train", [&] { return run(argc, argv); });
}
