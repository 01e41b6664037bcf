// poscom-table51: thesis table 5.1 in simulation (see table51.h). Usage,
// options and exit codes: kInfo / options() below (poscom-table51 --help).
#include "cli_args.h"
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_model.h"
#include "progress.h"
#include "table51.h"
#include "table51_data.h"

#include <cstdio>
#include <cstring>
#include <iostream>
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
    "poscom-table51 --order 5 --calibration-out table51.yml", ""};

struct Args {
  std::string csv; // empty: the thesis's table, built in
  std::string out;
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
      {"--poses", "N",
       "calibration poses of the target card, 1..10000 (default: 40)",
       [&](ArgReader &r) { a.o.calibration_poses = r.integer(1, 10000); }},
      {"--seed", "N", "seed of poses and noise, >= 0 (default: 1)",
       [&](ArgReader &r) { a.o.seed = uint64_t(r.integer(0)); }},
      {"--calibration-out", "FILE.yml|.txt",
       "also write the fitted DLT calibration (default: none)",
       [&](ArgReader &r) { a.out = r.value(); }},
  };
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
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-table51", [&] { return run(argc, argv); });
}
