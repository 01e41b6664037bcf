// poscom-table51: thesis table 5.1 in simulation (see table51.h). Usage,
// options and exit codes: kInfo / options() below (poscom-table51 --help).
#include "cli_args.h"
#include "poscom/core/error.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/correspondences.h"
#include "poscom/stereo/dlt_model.h"
#include "progress.h"
#include "table51.h"
#include "table51_data.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-table51", "[options]",
    "Simulates thesis table 5.1: calibrates the thesis's DLT from the "
    "target corners detected in rendered 768x494 stereo frames of a target "
    "card at CMM-known poses, then locates the six test positions of the "
    "table and prints true, computed and the thesis's CMM positions (mm) "
    "with their RMS errors. The thesis's table is built in. Progress goes "
    "to stderr when it is a terminal.",
    "poscom-table51 --order 5 --calibration-out table51.yml\n"
    "poscom-table51 --correspondences-out corr.csv --frames-out cases\n"
    "poscom-calibrate --model dlt --lens brown --width 768 --height 494 "
    "\\\n    --out dlt.yml corr.csv",
    ""};

struct Args {
  std::string csv; // empty: the thesis's table, built in
  std::string out, corr_out, frames_out;
  Table51Options o;
};

std::vector<Option> options(Args &a) {
  return {
      {"--thesis-csv", "FILE",
       "the table's positions as CSV, as tests/data/thesis/"
       "table_5_1_positions.csv (default: built in)",
       [&](ArgReader &r) { a.csv = r.value(); }},
      {"--projected", "",
       "projected corners + 0.05 px noise instead of rendering and "
       "detecting (default: render and detect)",
       [&](ArgReader &) { a.o.render = false; }},
      {"--order", "3|5",
       "lens polynomial order: 3 (the thesis's cubic) or 5 (default: 3)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         if (v != "3" && v != "5")
           throw UsageError("--order: '" + v + "' is not 3 or 5");
         a.o.lens_order = v == "3" ? 3 : 5;
       }},
      {"--lens", "polynomial|brown",
       "lens of the DLT: the polynomial of --order, or brown (OpenCV's k1 k2 "
       "p1 p2 k3, the rendered lens's form); brown writes .yml or .json only "
       "(default: polynomial)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         if (v != "polynomial" && v != "brown")
           throw UsageError("--lens: '" + v + "' is not polynomial or brown");
         a.o.dlt_lens = v == "brown" ? DltLens::kBrown : DltLens::kPolynomial;
       }},
      {"--poses", "N",
       "calibration poses of the target card, 1..10000 (default: 40)",
       [&](ArgReader &r) { a.o.calibration_poses = r.integer(1, 10000); }},
      {"--seed", "N", "seed of poses and noise, >= 0 (default: 1)",
       [&](ArgReader &r) { a.o.seed = uint64_t(r.integer(0)); }},
      {"--calibration-out", "FILE.yml|.txt",
       "also write the fitted DLT calibration (default: none)",
       [&](ArgReader &r) { a.out = r.value(); }},
      {"--correspondences-out", "FILE.csv",
       "also write the calibration's corners and measured world points "
       "(docs/correspondences.md), for poscom-calibrate (default: none)",
       [&](ArgReader &r) { a.corr_out = r.value(); }},
      {"--frames-out", "DIR",
       "also write the rendered frames of the table's cases, "
       "DIR/left_NNNN.png and DIR/right_NNNN.png (frame N = the Nth case), "
       "and their truth, DIR/truth.json as poscom-render's (default: none)",
       [&](ArgReader &r) { a.frames_out = r.value(); }},
  };
}

// The cases as poscom-render writes a sequence, for the elements and tools
// that read pictures.
void write_case_frames(const Table51Result &r, const std::string &dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw Error(dir + ": cannot create: " + ec.message());
  std::string truth = "{\"poscom_truth\": 1, \"frames\": [\n";
  for (size_t f = 0; f < r.case_scenes.size(); ++f) {
    for (int v = 0; v < 2; ++v) {
      char name[32];
      std::snprintf(name, sizeof name, "/%s_%04zu.png", v ? "right" : "left",
                    f);
      const std::string path = dir + name;
      if (!cv::imwrite(path, render_view(r.case_scenes[f], v).image))
        throw Error(path + ": cannot write");
    }
    truth += truth_json(r.case_scenes[f], int(f)) +
             (f + 1 < r.case_scenes.size() ? ",\n" : "\n");
  }
  truth += "]}\n";
  const std::string path = dir + "/truth.json";
  std::ofstream out(path);
  out << truth;
  if (!out.flush())
    throw Error(path + ": cannot write");
}

int run(int argc, char **argv) {
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return 0;
  const std::string &csv = a.csv, &out = a.out;
  Progress progress("poscom-table51", "calibration poses",
                    a.o.calibration_poses);
  Table51Options &o = a.o;
  o.progress = [&](int done, int) { progress.update(done); };
  std::istringstream builtin(kThesisTable51Csv);
  const Table51Result r = simulate_table51(
      csv.empty() ? parse_table51_csv(builtin, "built-in table 5.1")
                  : load_table51_csv(csv),
      o);
  progress.finish();
  std::cout << format_table51(r);
  if (!out.empty())
    save_stereo_calibration(DltStereoModel(r.model), out);
  if (!a.corr_out.empty())
    save_correspondences_csv(r.correspondences, a.corr_out);
  if (!a.frames_out.empty())
    write_case_frames(r, a.frames_out);
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-table51", [&] { return run(argc, argv); });
}
