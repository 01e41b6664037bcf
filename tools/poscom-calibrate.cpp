// poscom-calibrate: fit the stereo model to a correspondence CSV
// (docs/correspondences.md), or the pinhole model to stereo images of a
// chessboard or ChArUco board (docs/board-calibration.md), and write the
// calibration file. Usage, options and exit codes: kInfo / options() below
// (poscom-calibrate --help).
#include "cli_args.h"
#include "image_io.h"
#include "poscom/core/error.h"
#include "poscom/stereo/board_calibration.h"
#include "poscom/stereo/dlt_calibration.h"
#include "poscom/stereo/pinhole_calibration.h"
#include "progress.h"

#include <cstdio>
#include <glob.h>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-calibrate",
    "--width W --height H --out FILE [options] CORRESPONDENCES.csv\n"
    "       poscom-calibrate --model pinhole --board SPEC --left 'PATTERN' "
    "--right 'PATTERN' --out FILE [options]",
    "Fits the stereo model (the thesis's DLT with its lens polynomial, or a "
    "pinhole model with OpenCV distortion) to a correspondence CSV "
    "(docs/correspondences.md, e.g. from poscom-collect) and writes the "
    "calibration file (docs/calibration-files.md; the format follows the "
    "extension of --out: .yml, .json, or .txt for the thesis's 15-row DLT "
    "text). The report (RMS and worst residual per camera, outliers, "
    "parameter standard deviations, predicted 3D uncertainty) goes to "
    "stdout; the fit's iterations are shown on stderr when it is a "
    "terminal.\n\n"
    "Without measured target positions: --board with --left and --right "
    "image patterns calibrates the pinhole model from stereo pairs of a "
    "chessboard or ChArUco board (docs/board-calibration.md); the image "
    "size comes from the images, the report is the same.",
    "poscom-calibrate --model dlt --width 768 --height 494 --out rig.yml "
    "corr.csv\n"
    "poscom-calibrate --model pinhole --board chessboard:9x6:40 \\\n"
    "    --left 'pairs/left_*.png' --right 'pairs/right_*.png' --out rig.yml",
    ""};

struct Args {
  std::string model = "dlt", out, plot, csv;
  bool model_given = false, order_given = false, lens_given = false;
  double plot_scale = 0;
  CalibrationOptions o;
  // Board route.
  std::string board_text, left, right;
  BoardCalibrationOptions b;
};

BoardSpec board_arg(const std::string &text) {
  try {
    return parse_board_spec(text);
  } catch (const Error &e) {
    std::string m = e.what();
    if (m.rfind("board: ", 0) == 0)
      m = m.substr(7);
    throw UsageError("--board: " + m);
  }
}

std::vector<Option> options(Args &a) {
  return {
      {"--model", "dlt|pinhole", "the stereo model to fit (default: dlt)",
       [&](ArgReader &r) {
         a.model = r.value();
         a.model_given = true;
         if (a.model != "dlt" && a.model != "pinhole")
           throw UsageError("--model: '" + a.model + "' is not dlt or pinhole");
       }},
      {"--width", "W",
       "image width of both cameras in pixels, 1..65536 (required for a CSV; "
       "with --board the images must have it)",
       [&](ArgReader &r) { a.o.image_width = r.integer(1, 65536); }},
      {"--height", "H",
       "image height of both cameras in pixels, 1..65536 (required for a "
       "CSV; with --board the images must have it)",
       [&](ArgReader &r) { a.o.image_height = r.integer(1, 65536); }},
      {"--order", "1..7",
       "lens polynomial order of the DLT model: 3 is the thesis's cubic and "
       "the only one the .txt file holds, 5 follows strong radial "
       "distortion closer (default: 3)",
       [&](ArgReader &r) {
         a.o.lens_order = r.integer(1, 7);
         a.order_given = true;
       }},
      {"--lens", "polynomial|brown",
       "lens of the DLT model: the thesis's correction polynomial (--order), "
       "or brown, OpenCV's k1 k2 p1 p2 k3 about the principal point: 5 "
       "terms instead of the cubic's 14, poses as the pinhole model's on a "
       "lens of that form; .yml or .json only (default: brown for .yml and "
       ".json, polynomial for .txt or with --order)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         if (v != "polynomial" && v != "brown")
           throw UsageError("--lens: '" + v + "' is not polynomial or brown");
         a.o.dlt_lens = v == "brown" ? DltLens::kBrown : DltLens::kPolynomial;
         a.lens_given = true;
       }},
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
      {"--board", "SPEC",
       "calibrate the pinhole model from images of a board instead of a "
       "CSV: chessboard:COLSxROWS:SQUARE_MM (inner corners, COLS != ROWS) "
       "or charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT (squares; DICT e.g. "
       "DICT_5X5_100); needs --left and --right (default: none)",
       [&](ArgReader &r) {
         a.board_text = r.value();
         a.b.board = board_arg(a.board_text);
       }},
      {"--left", "PATTERN",
       "left images of the board pairs: a file name pattern (* ? [...], "
       "quoted so the shell leaves it alone), taken in name order",
       [&](ArgReader &r) { a.left = r.value(); }},
      {"--right", "PATTERN",
       "right images, as --left; the n-th right image pairs with the n-th "
       "left one",
       [&](ArgReader &r) { a.right = r.value(); }},
      {"--min-pairs", "N",
       "pairs with the board found in both images needed, 3..1000 (default: "
       "5; 15 or more spread over the view and tilted up to 40 deg give a "
       "good calibration)",
       [&](ArgReader &r) { a.b.min_pairs = r.integer(3, 1000); }},
      {"--fix-k3", "",
       "board route: fit k1 k2 p1 p2 and keep k3 = 0, for lenses with "
       "little distortion (default: fit k3 too)",
       [&](ArgReader &) { a.b.fit_k3 = false; }},
  };
}

/// Files matching `pattern`, in name order (glob(3) sorts them).
std::vector<std::string> expand(const std::string &pattern) {
  glob_t g{};
  const int rc = glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> out;
  for (size_t i = 0; rc == 0 && i < g.gl_pathc; ++i)
    out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  if (out.empty())
    throw Error(pattern + ": no file matches");
  return out;
}

/// Detects the board in every pair; the image size is that of the first
/// image and every other must have it.
std::vector<BoardPair> detect_pairs(Args &a) {
  const std::vector<std::string> files[2] = {expand(a.left), expand(a.right)};
  if (files[0].size() != files[1].size())
    throw Error(a.right + ": matches " + std::to_string(files[1].size()) +
                " files, " + a.left + " " + std::to_string(files[0].size()) +
                ": the pairs must match one to one");
  std::vector<BoardPair> pairs(files[0].size());
  Progress progress("poscom-calibrate", "finding the board",
                    int(2 * pairs.size()));
  for (size_t i = 0; i < pairs.size(); ++i) {
    pairs[i].name = files[0][i] + " + " + files[1][i];
    for (int v = 0; v < 2; ++v) {
      const std::string &f = files[v][i];
      const cv::Mat img = load_gray_image(f);
      if (a.b.image_width == 0) {
        a.b.image_width = img.cols;
        a.b.image_height = img.rows;
      }
      if (img.cols != a.b.image_width || img.rows != a.b.image_height)
        throw Error(f + ": image size: " + std::to_string(img.cols) + "x" +
                    std::to_string(img.rows) + ", expected " +
                    std::to_string(a.b.image_width) + "x" +
                    std::to_string(a.b.image_height));
      pairs[i].view[v] = detect_board(img, a.b.board, a.b.min_corners);
      progress.update(int(2 * i) + v + 1);
    }
  }
  progress.finish();
  return pairs;
}

int run_board(Args &a) {
  if (a.model_given && a.model != "pinhole")
    throw UsageError("--board: fits the pinhole model, not --model " + a.model);
  if (!a.csv.empty())
    throw UsageError("'" + a.csv +
                     "': --board takes its corners from "
                     "--left/--right images, not a CSV");
  if (a.left.empty() || a.right.empty())
    throw UsageError("--board: needs --left PATTERN and --right PATTERN");
  if (a.out.empty())
    throw UsageError("need --out FILE");
  a.b.image_width = a.o.image_width;
  a.b.image_height = a.o.image_height;
  a.b.outlier_sigma = a.o.outlier_sigma;
  a.b.uncertainty_grid = a.o.uncertainty_grid;
  const std::vector<BoardPair> pairs = detect_pairs(a);
  const BoardCalibration cal =
      calibrate_boards(pairs, a.b, a.left + " + " + a.right);
  PinholeStereoModel fitted(cal.params);
  fitted.set_calibration_sigma_mm(cal.report.predicted_median_mm);
  save_stereo_calibration(fitted, a.out);
  std::cout << a.b.board.describe() << "\n"
            << format_board_stats(cal.stats) << format_report(cal.report);
  if (!a.plot.empty()) {
    const cv::Mat img = plot_residuals(cal.report, cal.corners, a.b.image_width,
                                       a.b.image_height, a.plot_scale);
    if (!cv::imwrite(a.plot, img))
      throw Error(a.plot + ": cannot write plot");
  }
  std::fprintf(stderr, "poscom-calibrate: wrote %s\n", a.out.c_str());
  return 0;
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
  if (!a.board_text.empty())
    return run_board(a);
  if (!a.left.empty() || !a.right.empty())
    throw UsageError("--left/--right: board images need --board SPEC");
  std::string &model = a.model, &out = a.out, &plot = a.plot, &csv = a.csv;
  const double plot_scale = a.plot_scale;
  CalibrationOptions &o = a.o;
  Progress progress("poscom-calibrate", "fitting", 0);
  o.lm.progress = [&](const std::string &s) { progress.phase(s, 0); };
  if (csv.empty() || out.empty())
    throw UsageError("need a correspondence CSV and --out FILE");
  if (o.image_width == 0 || o.image_height == 0)
    throw UsageError("need --width and --height of the images");
  const bool txt_out =
      out.size() >= 4 && out.compare(out.size() - 4, 4, ".txt") == 0;
  // The Brown lens by default where the file can hold it: the cubic's 14
  // lens terms carry the corners' noise into the poses (1.18x the pinhole
  // model's pose error on 6 frames of the cell; Brown 1.00x).
  if (!a.lens_given && model == "dlt" && !txt_out && !a.order_given)
    o.dlt_lens = DltLens::kBrown;
  if (o.dlt_lens == DltLens::kBrown) {
    if (model != "dlt")
      throw UsageError("--lens brown: a lens of the dlt model; the pinhole "
                       "model has its own");
    if (a.order_given)
      throw UsageError("--order: a polynomial's order, not --lens brown's");
    if (out.size() >= 4 && out.compare(out.size() - 4, 4, ".txt") == 0)
      throw UsageError("--lens brown: the thesis's .txt file holds the "
                       "polynomial only; write .yml or .json");
  }
  const auto corr = load_correspondences_csv(csv);
  CalibrationReport rep;
  // The predicted 3D error goes into the file: poses then carry it in
  // their covariance (the .txt layout of the thesis has no room for it).
  if (model == "dlt") {
    const DltCalibration cal = calibrate_dlt(corr, o, csv);
    DltStereoModel fitted(cal.params);
    fitted.set_calibration_sigma_mm(cal.report.predicted_median_mm);
    save_stereo_calibration(fitted, out);
    rep = cal.report;
  } else {
    const PinholeCalibration cal = calibrate_pinhole(corr, o, csv);
    PinholeStereoModel fitted(cal.params);
    fitted.set_calibration_sigma_mm(cal.report.predicted_median_mm);
    save_stereo_calibration(fitted, out);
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
