// poscom-train: target brightness calibration from images (thesis 4.2,
// appendix A). Options apply to the images that follow them.
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/core/image_io.h"
#include "poscom/detect/detector.h"
#include "poscom/train/brightness_training.h"
#include "poscom/train/gray_step_response.h"
#include "poscom/train/printer_response.h"
#include "poscom/train/seed_locate.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

using namespace poscom;

namespace {

const char *kUsage =
    R"(usage: poscom-train [options] IMAGE... --out CATALOG.json

Options apply to the images after them:
  --camera NAME        camera the next images come from (default "camera")
  --condition LABEL    row label of the next images (default: file name)
  --id N               the target in the next images is target N
  --label-with FILE    name the targets found by the nearest entry of this
                       catalog (several targets per image)
  --seed X,Y           locate the target by a point on one of its stripes
  --rect X,Y,W,H       locate the target inside this rectangle
  --auto               back to the detector (loose catalog 0.03..0.97)
  --gamma G --black B --white W   camera response (linearise first)
  --steps-rect X,Y,W,H the next image is a gray-step chart in this rect:
                       fit the camera response and use it from then on
  --steps-grays 0,32,...  printed gray levels of the chart's patches
  --probes N           probes per functional region (default 16)
Outputs:
  --out FILE           trained catalog (JSON; ratio, tolerance from the
                       spread at 99.9 %, ratio_stddev, min_gradient, camera)
  --csv FILE           appendix A table (every probe) as CSV
  --markdown FILE      appendix A blocks + table 4.3 summary in Markdown
  --expect FILE        catalog the targets were printed for: gamma check
)";

std::vector<double> parse_list(const std::string &opt, const std::string &s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception &) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw Error(opt + ": \"" + item + "\" is not a number");
    v.push_back(x);
  }
  return v;
}

std::vector<double> parse_fixed(const std::string &opt, const std::string &s,
                                size_t n) {
  const auto v = parse_list(opt, s);
  if (v.size() != n)
    throw Error(opt + ": expected " + std::to_string(n) +
                " comma-separated numbers");
  return v;
}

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

void fit_steps(const cv::Mat &img, const std::string &file, State &st) {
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

int run(int argc, char **argv) {
  State st;
  std::vector<TargetMeasurement> measurements;
  std::string out, csv, md;
  std::optional<Catalog> expect;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
        throw Error(a + ": needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--camera") {
      st.camera = value();
    } else if (a == "--condition") {
      st.condition = value();
    } else if (a == "--id") {
      st.id = static_cast<int>(parse_fixed(a, value(), 1)[0]);
    } else if (a == "--label-with") {
      st.label_with = load_catalog(value());
    } else if (a == "--seed") {
      const auto v = parse_fixed(a, value(), 2);
      st.locate = Locate::kSeed, st.seed = {v[0], v[1]};
    } else if (a == "--rect") {
      const auto v = parse_fixed(a, value(), 4);
      st.locate = Locate::kRect;
      st.rect = cv::Rect(int(v[0]), int(v[1]), int(v[2]), int(v[3]));
    } else if (a == "--auto") {
      st.locate = Locate::kDetector;
    } else if (a == "--gamma") {
      st.response.gamma = parse_fixed(a, value(), 1)[0];
    } else if (a == "--black") {
      st.response.black_level_dn = parse_fixed(a, value(), 1)[0];
    } else if (a == "--white") {
      st.response.white_level_dn = parse_fixed(a, value(), 1)[0];
    } else if (a == "--steps-rect") {
      const auto v = parse_fixed(a, value(), 4);
      st.steps_rect = cv::Rect(int(v[0]), int(v[1]), int(v[2]), int(v[3]));
    } else if (a == "--steps-grays") {
      st.steps_grays = parse_list(a, value());
    } else if (a == "--probes") {
      st.probe.probes_per_region =
          static_cast<int>(parse_fixed(a, value(), 1)[0]);
    } else if (a == "--out") {
      out = value();
    } else if (a == "--csv") {
      csv = value();
    } else if (a == "--markdown") {
      md = value();
    } else if (a == "--expect") {
      expect = load_catalog(value());
    } else if (!a.empty() && a[0] == '-') {
      throw Error(a + ": unknown option (see --help)");
    } else {
      const cv::Mat img = load_gray_image(a);
      if (st.steps_rect) {
        fit_steps(img, a, st);
        continue;
      }
      st.probe.response = st.response;
      for (const auto &[id, v] : locate(img, a, st)) {
        TargetMeasurement m;
        m.id = id, m.camera = st.camera;
        m.condition = st.condition.empty() ? base_name(a) : st.condition;
        m.probes = probe_target(img, v, st.probe, &m.stats);
        std::printf("%s: target %d: %d of %d probes valid\n", a.c_str(), id,
                    m.stats.valid, m.stats.requested);
        measurements.push_back(m);
      }
    }
  }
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
  try {
    return run(argc, argv);
  } catch (const Error &e) {
    std::fprintf(stderr, "poscom-train: %s\n", e.what());
    return 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "poscom-train: unexpected error: %s\n", e.what());
    return 2;
  }
}
