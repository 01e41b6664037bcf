// poscom-calibrate: fit the stereo model to a correspondence CSV
// (docs/correspondences.md) and write the calibration file. Usage, options
// and exit codes: kInfo / options() below (poscom-calibrate --help).
#include "cli_args.h"
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_calibration.h"
#include "poscom/stereo/pinhole_calibration.h"
#include "progress.h"

#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-calibrate",
    "--width W --height H --out FILE [options] CORRESPONDENCES.csv",
    "Fits the stereo model (the thesis's DLT with its lens polynomial, or a "
    "pinhole model with OpenCV distortion) to a correspondence CSV "
    "(docs/correspondences.md, e.g. from poscom-collect) and writes the "
    "calibration file (docs/calibration-files.md; the format follows the "
    "extension of --out: .yml, .json, or .txt for the thesis's 15-row DLT "
    "text). The report (RMS and worst residual per camera, outliers, "
    "parameter standard deviations, predicted 3D uncertainty) goes to "
    "stdout; the fit's iterations are shown on stderr when it is a "
    "terminal.",
    "poscom-calibrate --model dlt --width 768 --height 494 --out rig.yml "
    "corr.csv",
    ""};

struct Args {
  std::string model = "dlt", out, plot, csv;
  double plot_scale = 0;
  CalibrationOptions o;
};

std::vector<Option> options(Args &a) {
  return {
      {"--model", "dlt|pinhole", "the stereo model to fit (default: dlt)",
       [&](ArgReader &r) {
         a.model = r.value();
         if (a.model != "dlt" && a.model != "pinhole")
           throw UsageError("--model: '" + a.model + "' is not dlt or pinhole");
       }},
      {"--width", "W",
       "image width of both cameras in pixels, 1..65536 (required)",
       [&](ArgReader &r) { a.o.image_width = r.integer(1, 65536); }},
      {"--height", "H",
       "image height of both cameras in pixels, 1..65536 (required)",
       [&](ArgReader &r) { a.o.image_height = r.integer(1, 65536); }},
      {"--order", "1..7",
       "lens polynomial order of the DLT model: 3 is the thesis's cubic and "
       "the only one the .txt file holds, 5 follows strong radial "
       "distortion closer (default: 3)",
       [&](ArgReader &r) { a.o.lens_order = r.integer(1, 7); }},
      {"--passes", "N",
       "staged passes (linear DLT, lens polynomial, corrected pixels), "
       "1..100 (default: 2, as the thesis)",
       [&](ArgReader &r) { a.o.staged_passes = r.integer(1, 100); }},
      {"--no-refine", "",
       "skip the joint Levenberg-Marquardt refinement of every parameter "
       "after the passes (default: refine)",
       [&](ArgReader &) { a.o.refine = false; }},
      {"--plot", "FILE.png",
       "also write a plot of the residual vectors per camera (default: none)",
       [&](ArgReader &r) { a.plot = r.value(); }},
      {"--plot-scale", "S",
       "residual arrow length in plot pixels per pixel of residual; 0 = "
       "automatic (default: 0)",
       [&](ArgReader &r) {
         a.plot_scale = r.number();
         if (a.plot_scale < 0)
           throw UsageError("--plot-scale: must be >= 0 (0: automatic)");
       }},
      {"--out", "FILE",
       "calibration file to write: .yml, .json or .txt (required)",
       [&](ArgReader &r) { a.out = r.value(); }},
  };
}

int run(int argc, char **argv) {
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a),
                          [&](const std::string &f) {
                            if (!a.csv.empty())
                              throw UsageError("'" + f +
                                               "': only one correspondence "
                                               "CSV");
                            a.csv = f;
                          }))
    return 0;
  std::string &model = a.model, &out = a.out, &plot = a.plot, &csv = a.csv;
  const double plot_scale = a.plot_scale;
  CalibrationOptions &o = a.o;
  Progress progress("poscom-calibrate", "fitting", 0);
  o.lm.progress = [&](const std::string &s) { progress.phase(s, 0); };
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
  progress.finish();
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
  return run_tool("poscom-calibrate", [&] { return run(argc, argv); });
}
