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
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace poscom;

namespace {

// The whole file; a folder or a read error is a file error naming it.
std::string read_text(const std::string &path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(path + ": cannot read file");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad())
    throw Error(path + ": read error");
  return s.str();
}

const char *kUsage =
    "usage: poscom-collect (--detections FILE | --left FILE --right FILE) "
    "--measured FILE [--catalog FILE] [--vertices 4|8] [--no-half-turn] "
    "[--out FILE.csv]\n";

int run(int argc, char **argv) {
  std::string both, left, right, measured, catalog_path, out;
  CollectOptions o;
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      std::fputs(kUsage, stderr);
      return 0;
    } else if (args.is("--detections")) {
      both = args.value();
    } else if (args.is("--left")) {
      left = args.value();
    } else if (args.is("--right")) {
      right = args.value();
    } else if (args.is("--measured")) {
      measured = args.value();
    } else if (args.is("--catalog")) {
      catalog_path = args.value();
    } else if (args.is("--vertices")) {
      const std::string v = args.value();
      if (v != "4" && v != "8")
        throw UsageError("--vertices: '" + v + "' is not 4 or 8");
      o.vertices = v == "4" ? 4 : 8;
    } else if (args.is("--no-half-turn")) {
      o.resolve_half_turn = false;
    } else if (args.is("--out")) {
      out = args.value();
    } else if (args.is_option()) {
      args.unknown();
    } else {
      throw UsageError("'" + args.arg() + "': unexpected argument");
    }
  }
  if (measured.empty() || (both.empty() && (left.empty() || right.empty())))
    throw UsageError("need --measured and --detections or --left and --right");
  if (!both.empty() && (!left.empty() || !right.empty()))
    throw UsageError("--detections: not together with --left / --right");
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
}

} // namespace

int main(int argc, char **argv) {
  return run_tool(
      "poscom-collect", [&] { return run(argc, argv); }, kUsage);
}
