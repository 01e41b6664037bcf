// poscom-table51: thesis table 5.1 in simulation (see stereo/table51.h).
//   poscom-table51 [--thesis-csv FILE] [--projected] [--order 3|5]
//                  [--poses N] [--seed N] [--calibration-out FILE]
#include "poscom/core/cli_args.h"
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_model.h"
#include "poscom/stereo/table51.h"
#include "table51_data.h"

#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>

using namespace poscom;

namespace {

const char *kUsage =
    "usage: poscom-table51 [--thesis-csv FILE] [--projected] [--order 3|5] "
    "[--poses N] [--seed N] [--calibration-out FILE.yml|.txt]\n"
    "  Simulates thesis table 5.1: calibrates the thesis DLT from detected "
    "target corners in rendered 768x494 stereo frames, then locates the six "
    "test positions.\n"
    "  --order      lens polynomial order: 3 (the thesis's cubic) or 5\n"
    "  --poses      calibration poses of the target card, 1..10000 "
    "(default 40)\n"
    "  --projected  projected corners + 0.05 px noise instead of rendering "
    "and detecting\n";

int run(int argc, char **argv) {
  std::string csv; // empty: the thesis's table, built in
  std::string out;
  Table51Options o;
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      std::fputs(kUsage, stderr);
      return 0;
    } else if (args.is("--thesis-csv")) {
      csv = args.value();
    } else if (args.is("--projected")) {
      o.render = false;
    } else if (args.is("--order")) {
      const std::string v = args.value();
      if (v != "3" && v != "5")
        throw UsageError("--order: '" + v + "' is not 3 or 5");
      o.lens_order = v == "3" ? 3 : 5;
    } else if (args.is("--poses")) {
      o.calibration_poses = args.integer(1, 10000);
    } else if (args.is("--seed")) {
      o.seed = uint64_t(args.integer(0));
    } else if (args.is("--calibration-out")) {
      out = args.value();
    } else {
      args.unknown();
    }
  }
  std::istringstream builtin(kThesisTable51Csv);
  const Table51Result r = simulate_table51(
      csv.empty() ? parse_table51_csv(builtin, "built-in table 5.1")
                  : load_table51_csv(csv),
      o);
  std::cout << format_table51(r);
  if (!out.empty())
    save_stereo_calibration(DltStereoModel(r.model), out);
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool(
      "poscom-table51", [&] { return run(argc, argv); }, kUsage);
}
