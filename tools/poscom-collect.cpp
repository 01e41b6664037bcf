// poscom-collect: detections of a stereo sequence + measured target
// positions -> calibration correspondence CSV (thesis 5.2; formats in
// stereo/collect.h).
//   poscom-collect --detections FILE            (one file, "view" per line)
//   poscom-collect --left FILE --right FILE
//                  --measured FILE [--catalog FILE] [--vertices 4|8]
//                  [--no-half-turn] [--out FILE.csv]
#include "poscom/core/cli_args.h"
#include "poscom/core/error.h"
#include "poscom/stereo/collect.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace poscom;

namespace {

std::string read_text(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot read file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void usage() {
  std::fprintf(stderr,
               "usage: poscom-collect (--detections FILE | --left FILE "
               "--right FILE) --measured FILE [--catalog FILE] [--vertices "
               "4|8] [--no-half-turn] [--out FILE.csv]\n");
}

} // namespace

int main(int argc, char **argv) {
  std::string both, left, right, measured, catalog_path, out;
  CollectOptions o;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc)
          throw Error(a + ": missing value");
        return argv[++i];
      };
      if (a == "--detections")
        both = next();
      else if (a == "--left")
        left = next();
      else if (a == "--right")
        right = next();
      else if (a == "--measured")
        measured = next();
      else if (a == "--catalog")
        catalog_path = next();
      else if (a == "--vertices")
        o.vertices = parse_int_arg(a, next());
      else if (a == "--no-half-turn")
        o.resolve_half_turn = false;
      else if (a == "--out")
        out = next();
      else if (a == "-h" || a == "--help") {
        usage();
        return 0;
      } else
        throw Error(a + ": unknown option");
    }
    if (measured.empty() || (both.empty() && (left.empty() || right.empty())))
      throw Error("need --measured and --detections or --left and --right");
    DetectionSequence seq;
    if (!both.empty())
      read_detection_lines(read_text(both), both, -1, seq);
    else {
      read_detection_lines(read_text(left), left, 0, seq);
      read_detection_lines(read_text(right), right, 1, seq);
    }
    const Catalog catalog = catalog_path.empty() ? Catalog::thesis_default()
                                                 : load_catalog(catalog_path);
    const MeasuredSequence m =
        read_measured_positions(read_text(measured), measured, catalog);
    CollectStats st;
    const auto c = collect_correspondences(seq, m, o, &st);
    if (out.empty())
      std::cout << correspondences_csv(c);
    else
      save_correspondences_csv(c, out);
    std::fprintf(stderr,
                 "poscom-collect: %zu correspondences from %d targets in %d "
                 "frames; skipped: one view only %d, not measured %d, "
                 "duplicate id %d, missing vertex %d; half turns resolved "
                 "left %d right %d\n",
                 c.size(), st.targets_used, st.frames, st.skipped_missing_view,
                 st.skipped_not_measured, st.skipped_duplicate_id,
                 st.skipped_missing_vertex, st.half_turns[0], st.half_turns[1]);
    return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "poscom-collect: %s\n", e.what());
    usage();
    return 2;
  }
}
