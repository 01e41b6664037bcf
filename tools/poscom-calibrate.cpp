// poscom-calibrate: fit the stereo model to a correspondence CSV (docs/correspondences.md) and write the calibration file.
//   poscom-calibrate --model dlt|pinhole --width W --height H
//                    [--order 1..7] [--passes N] [--no-refine]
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

const char *kUsage =
    "usage: poscom-calibrate --model dlt|pinhole --width W --height H "
    "[--order 1..7] [--passes N] [--no-refine] [--plot FILE.png] "
    "[--plot-scale S] --out FILE.yml|.json|.txt CORRESPONDENCES.csv\n";

int run(int argc, char **argv) {
  std::string model = "dlt", out, plot, csv;
  double plot_scale = 0;
  CalibrationOptions o;
  o.lm.progress = [](const std::string &s) {
    std::fprintf(stderr, "%s\n", s.c_str());
  };
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      std::fputs(kUsage, stderr);
      return 0;
    } else if (args.is("--model")) {
      model = args.value();
      if (model != "dlt" && model != "pinhole")
        throw UsageError("--model: '" + model + "' is not dlt or pinhole");
    } else if (args.is("--width")) {
      o.image_width = args.integer(1, 65536);
    } else if (args.is("--height")) {
      o.image_height = args.integer(1, 65536);
    } else if (args.is("--order")) {
      o.lens_order = args.integer(1, 7);
    } else if (args.is("--passes")) {
      o.staged_passes = args.integer(1, 100);
    } else if (args.is("--no-refine")) {
      o.refine = false;
    } else if (args.is("--plot")) {
      plot = args.value();
    } else if (args.is("--plot-scale")) {
      plot_scale = args.number();
      if (plot_scale < 0)
        throw UsageError("--plot-scale: must be >= 0 (0: automatic)");
    } else if (args.is("--out")) {
      out = args.value();
    } else if (args.is_option()) {
      args.unknown();
    } else if (!csv.empty()) {
      throw UsageError("'" + args.arg() + "': only one correspondence CSV");
    } else {
      csv = args.arg();
    }
  }
  if (csv.empty() || out.empty())
    throw UsageError("need a correspondence CSV and --out FILE");
  if (o.image_width == 0 || o.image_height == 0)
    throw UsageError("need --width and --height of the images");
  const auto corr = load_correspondences_csv(csv);
  CalibrationReport rep;
  if (model == "dlt") {
    const DltCalibration cal = calibrate_dlt(corr, o, csv);
    save_stereo_calibration(DltStereoModel(cal.params), out);
    rep = cal.report;
  } else {
    const PinholeCalibration cal = calibrate_pinhole(corr, o, csv);
    save_stereo_calibration(PinholeStereoModel(cal.params), out);
    rep = cal.report;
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
}

} // namespace

int main(int argc, char **argv) {
  return run_tool(
      "poscom-calibrate", [&] { return run(argc, argv); }, kUsage);
}
