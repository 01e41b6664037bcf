// poscom-collect: detections of a stereo sequence + measured target
// positions -> calibration correspondence CSV (thesis 5.2; formats in
// stereo/collect.h). Usage, options and exit codes: kInfo / options() below
// (poscom-collect --help).
#include "cli_args.h"
#include "poscom/core/error.h"
#include "poscom/stereo/collect.h"
#include "progress.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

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

const ToolInfo kInfo = {
    "poscom-collect",
    "(--detections FILE | --left FILE --right FILE) --measured FILE "
    "[options]",
    "Pairs the detections of a stereo sequence (detection JSON lines of "
    "poscom-detect or poscomjson) with the measured positions of the "
    "targets in each frame (e.g. by a CMM, thesis 5.2) and writes the "
    "calibration correspondence CSV (docs/correspondences.md) that "
    "poscom-calibrate reads: one row per target vertex seen in both views. "
    "The counts of what was used and skipped go to stderr; the steps are "
    "shown on stderr when it is a terminal.",
    "poscom-collect --detections dets.jsonl --measured cmm.json --out "
    "corr.csv",
    ""};

struct Args {
  std::string both, left, right, measured, catalog_path, out;
  CollectOptions o;
};

std::vector<Option> options(Args &a) {
  return {
      {"--detections", "FILE",
       "detection lines of both views in one file, told apart by \"view\"",
       [&](ArgReader &r) { a.both = r.value(); }},
      {"--left", "FILE", "detection lines of the left view",
       [&](ArgReader &r) { a.left = r.value(); }},
      {"--right", "FILE", "detection lines of the right view",
       [&](ArgReader &r) { a.right = r.value(); }},
      {"--measured", "FILE",
       "measured targets per frame, mm: JSON (8 vertices or a pose per "
       "target; poscom-render's truth.json loads as is) or CSV "
       "frame,id,vertex,x,y,z of measured corners (required)",
       [&](ArgReader &r) { a.measured = r.value(); }},
      {"--catalog", "FILE",
       "target catalog, JSON (default: the thesis's seven targets)",
       [&](ArgReader &r) { a.catalog_path = r.value(); }},
      {"--vertices", "4|8",
       "vertices per target: 4, the external corners P1..P4 (as the "
       "thesis), or all 8 (default: 4)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         if (v != "4" && v != "8")
           throw UsageError("--vertices: '" + v + "' is not 4 or 8");
         a.o.vertices = v == "4" ? 4 : 8;
       }},
      {"--no-half-turn", "",
       "keep the detector's vertex labelling; by default a half turn "
       "between it and the measured labelling is resolved per target and "
       "view by the consistency of a linear DLT fitted to all of them",
       [&](ArgReader &) { a.o.resolve_half_turn = false; }},
      {"--out", "FILE.csv", "correspondence CSV to write (default: stdout)",
       [&](ArgReader &r) { a.out = r.value(); }},
  };
}

int run(int argc, char **argv) {
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return 0;
  const std::string &both = a.both, &left = a.left, &right = a.right,
                    &measured = a.measured, &catalog_path = a.catalog_path,
                    &out = a.out;
  const CollectOptions &o = a.o;
  if (measured.empty() || (both.empty() && (left.empty() || right.empty())))
    throw UsageError("need --measured and --detections or --left and --right");
  if (!both.empty() && (!left.empty() || !right.empty()))
    throw UsageError("--detections: not together with --left / --right");
  Progress progress("poscom-collect", "reading detections", 0);
  DetectionSequence seq;
  if (!both.empty())
    read_detection_lines(read_text(both), both, -1, seq);
  else {
    read_detection_lines(read_text(left), left, 0, seq);
    read_detection_lines(read_text(right), right, 1, seq);
  }
  const Catalog catalog = catalog_path.empty() ? Catalog::thesis_default()
                                               : load_catalog(catalog_path);
  progress.phase("reading measured positions", 0);
  const MeasuredSequence m =
      read_measured_positions(read_text(measured), measured, catalog);
  progress.phase("pairing", 0);
  CollectStats st;
  const auto c = collect_correspondences(seq, m, o, &st);
  progress.finish();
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
  return run_tool("poscom-collect", [&] { return run(argc, argv); });
}
