// poscom-calibrate: fit the stereo model to a correspondence CSV (DESIGN.md
// "Calibration correspondences") and write the calibration file.
//   poscom-calibrate --model dlt|pinhole --width W --height H
//                    [--order 3|5] [--passes N] [--no-refine]
//                    [--plot FILE.png] [--plot-scale S] --out FILE CSV
// The report (RMS and worst residual per camera, outliers, parameter
// standard deviations, predicted 3D uncertainty) goes to stdout, progress
// to stderr.
#include "poscom/core/cli_args.h"
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_calibration.h"
#include "poscom/stereo/pinhole_calibration.h"

#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

using namespace poscom;

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: poscom-calibrate --model dlt|pinhole --width W "
               "--height H [--order 3|5] [--passes N] [--no-refine] "
               "[--plot FILE.png] [--plot-scale S] --out FILE.yml|.json|.txt "
               "CORRESPONDENCES.csv\n");
}

} // namespace

int main(int argc, char **argv) {
  std::string model = "dlt", out, plot, csv;
  double plot_scale = 0;
  CalibrationOptions o;
  o.lm.progress = [](const std::string &s) {
    std::fprintf(stderr, "%s\n", s.c_str());
  };
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc)
          throw Error(a + ": missing value");
        return argv[++i];
      };
      if (a == "--model")
        model = next();
      else if (a == "--width")
        o.image_width = parse_int_arg(a, next());
      else if (a == "--height")
        o.image_height = parse_int_arg(a, next());
      else if (a == "--order")
        o.lens_order = parse_int_arg(a, next());
      else if (a == "--passes")
        o.staged_passes = parse_int_arg(a, next());
      else if (a == "--no-refine")
        o.refine = false;
      else if (a == "--plot")
        plot = next();
      else if (a == "--plot-scale")
        plot_scale = parse_double_arg(a, next());
      else if (a == "--out")
        out = next();
      else if (a == "-h" || a == "--help") {
        usage();
        return 0;
      } else if (!a.empty() && a[0] == '-')
        throw Error(a + ": unknown option");
      else
        csv = a;
    }
    if (csv.empty() || out.empty())
      throw Error("need a correspondence CSV and --out FILE");
    const auto corr = load_correspondences_csv(csv);
    CalibrationReport rep;
    if (model == "dlt") {
      const DltCalibration cal = calibrate_dlt(corr, o, csv);
      save_stereo_calibration(DltStereoModel(cal.params), out);
      rep = cal.report;
    } else if (model == "pinhole") {
      const PinholeCalibration cal = calibrate_pinhole(corr, o, csv);
      save_stereo_calibration(PinholeStereoModel(cal.params), out);
      rep = cal.report;
    } else {
      throw Error("--model: '" + model + "' is not dlt or pinhole");
    }
    std::cout << format_report(rep);
    if (!plot.empty()) {
      const cv::Mat img =
          plot_residuals(rep, corr, o.image_width, o.image_height, plot_scale);
      if (!cv::imwrite(plot, img))
        throw Error(plot + ": cannot write plot");
    }
    std::fprintf(stderr, "poscom-calibrate: wrote %s\n", out.c_str());
    return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "poscom-calibrate: %s\n", e.what());
    usage();
    return 2;
  }
}
