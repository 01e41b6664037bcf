// poscom-table51: thesis table 5.1 in simulation (see stereo/table51.h).
//   poscom-table51 [--thesis-csv FILE] [--projected] [--order N]
//                  [--poses N] [--seed N] [--calibration-out FILE]
#include "poscom/core/cli_args.h"
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_model.h"
#include "poscom/stereo/table51.h"

#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

using namespace poscom;

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: poscom-table51 [--thesis-csv FILE] [--projected] "
               "[--order 3|5] [--poses N] [--seed N] [--calibration-out "
               "FILE.yml|.txt]\n"
               "  Simulates thesis table 5.1: calibrates the thesis DLT from "
               "detected target corners in rendered 768x494 stereo frames, "
               "then locates the six test positions.\n"
               "  --projected  projected corners + 0.05 px noise instead of "
               "rendering and detecting\n");
}

} // namespace

int main(int argc, char **argv) {
  std::string csv = "../shared/thesis-data/table_5_1_positions.csv";
  std::string out;
  Table51Options o;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc)
          throw Error(a + ": missing value");
        return argv[++i];
      };
      if (a == "--thesis-csv")
        csv = next();
      else if (a == "--projected")
        o.render = false;
      else if (a == "--order")
        o.lens_order = parse_int_arg(a, next());
      else if (a == "--poses")
        o.calibration_poses = parse_int_arg(a, next());
      else if (a == "--seed")
        o.seed = std::stoull(next());
      else if (a == "--calibration-out")
        out = next();
      else if (a == "-h" || a == "--help") {
        usage();
        return 0;
      } else {
        usage();
        return 2;
      }
    }
    const Table51Result r = simulate_table51(load_table51_csv(csv), o);
    std::cout << format_table51(r);
    if (!out.empty())
      save_stereo_calibration(DltStereoModel(r.model), out);
    return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "poscom-table51: %s\n", e.what());
    return 2;
  }
}
