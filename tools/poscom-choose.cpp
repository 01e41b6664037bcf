// poscom-choose: choose the largest set of targets whose brightness ratio
// ranges cannot be confused, from measured ratio tables (thesis tables
// 4.1 / 4.2), and report any set a user proposes. Usage, options and exit
// codes: kInfo / options() below (poscom-choose --help).
#include "cli_args.h"
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/train/ratio_table.h"
#include "poscom/train/target_set_choice.h"

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-choose", "--table [CAMERA=]FILE [--table ...] [options]",
    "Chooses the largest set of targets whose brightness-ratio ranges "
    "cannot be confused, from measured ratio tables (thesis tables 4.1 and "
    "4.2), and reports any set proposed with --set; the report goes to "
    "stdout.\n\n"
    "Tables: CSV, '#' comments, header \"condition,t1,t2,...\", one row per "
    "measurement condition, one column per candidate target.\n\n"
    "Rule: each candidate's readings are pooled over all cameras and "
    "conditions; readings beyond --outlier-sigmas robust sigmas (1.4826 "
    "MAD) of the median are reported and left out; the range is mean +- "
    "max(z*stddev, largest deviation), z the two-sided z of --confidence; "
    "the chosen set is the largest with pairwise disjoint ranges (ties: "
    "largest worst separation).",
    "poscom-choose --table cam1=table_4_1.csv --table cam2=table_4_2.csv \\\n"
    "    --out chosen.json",
    ""};

std::vector<int> parse_ids(const std::string &s) {
  std::vector<int> ids;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    ids.push_back(parse_int_arg("--set", item, 0, 1000000));
  if (ids.empty())
    throw UsageError("--set: no ids");
  return ids;
}

void print_candidates(const std::vector<CandidateStats> &cands, double z) {
  std::printf("candidates (z = %.3f):\n", z);
  std::printf("  id   n    mean  stddev     min     max   range\n");
  for (const auto &c : cands) {
    std::printf("  %2d %3d  %.4f  %.4f  %.3f  %.3f  %.4f..%.4f\n", c.id,
                c.samples, c.mean, c.stddev, c.min, c.max, c.range_min(),
                c.range_max());
    for (const auto &o : c.outliers)
      std::printf("     outlier: camera %s condition %s ratio %.3f (%.1f "
                  "robust sigmas from the median), left out\n",
                  o.sample.camera.c_str(), o.sample.condition.c_str(),
                  o.sample.ratio, o.robust_sigmas);
  }
}

void print_set(const char *title, const SetReport &r) {
  std::printf("%s: {", title);
  for (size_t i = 0; i < r.ids.size(); ++i)
    std::printf("%s%d", i ? ", " : "", r.ids[i]);
  std::printf("} (%zu targets)%s\n", r.ids.size(),
              r.any_overlap ? " - RANGES OVERLAP" : "");
  std::printf("  pair     sep(sigma)  range gap  P(lo->hi)  P(hi->lo)  "
              "readings in other range\n");
  for (const auto &p : r.pairs)
    std::printf("  %2d-%-2d   %8.2f  %+9.4f  %9.2e  %9.2e  %d%s\n", p.lower_id,
                p.upper_id, p.separation_sigmas, p.range_gap,
                p.p_lower_read_as_upper, p.p_upper_read_as_lower,
                p.samples_in_other_range, p.overlap ? "  OVERLAP" : "");
  std::printf("  worst separation %.2f sigma; expected confusion rate %.2e "
              "per reading\n",
              r.worst_separation_sigmas, r.confusion_rate);
}

void print_reference(const std::string &path) {
  const auto refs = load_reference_ranges(path);
  std::printf("reference ranges (%s):\n", path.c_str());
  for (size_t k = 1; k < refs.size(); ++k) {
    const auto &a = refs[k - 1], &b = refs[k];
    const double gap = b.min - a.max;
    std::printf("  %2d [%.3f, %.3f] - %2d [%.3f, %.3f]: gap %+.3f%s\n", a.id,
                a.min, a.max, b.id, b.min, b.max, gap,
                gap <= 0 ? "  OVERLAP" : "");
  }
}

struct Args {
  std::vector<std::pair<std::string, std::string>> tables; // camera, path
  TargetSetOptions opt;
  std::string set_arg, reference, out, out_set;
  std::vector<int> set_ids;
};

std::vector<Option> options(Args &a) {
  return {
      {"--table", "[CAMERA=]FILE",
       "a measured ratio table; CAMERA names its camera (default: camera1, "
       "camera2, ... in order); at least one, may be repeated",
       [&](ArgReader &r) {
         const std::string v = r.value();
         const auto eq = v.find('=');
         a.tables.emplace_back(eq == std::string::npos
                                   ? "camera" +
                                         std::to_string(a.tables.size() + 1)
                                   : v.substr(0, eq),
                               eq == std::string::npos ? v : v.substr(eq + 1));
       }},
      {"--confidence", "C",
       "confidence of each range, in (0, 1) (default: 0.999)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         a.opt.confidence = parse_double_arg("--confidence", v);
         if (!(a.opt.confidence > 0 && a.opt.confidence < 1))
           throw UsageError("--confidence: " + v + " is not in (0, 1)");
       }},
      {"--outlier-sigmas", "S",
       "readings farther than S robust sigmas from the median are left out, "
       "> 0 (default: 5)",
       [&](ArgReader &r) {
         a.opt.outlier_robust_sigmas = r.number();
         if (!(a.opt.outlier_robust_sigmas > 0))
           throw UsageError("--outlier-sigmas: must be > 0");
       }},
      {"--min-separation", "S",
       "separation demanded between adjacent ranges, in sigmas, >= 0 "
       "(default: 0)",
       [&](ArgReader &r) {
         a.opt.min_separation_sigmas = r.number();
         if (a.opt.min_separation_sigmas < 0)
           throw UsageError("--min-separation: must be >= 0");
       }},
      {"--set", "ID,ID,...", "also report this set of target ids",
       [&](ArgReader &r) {
         a.set_arg = r.value();
         a.set_ids = parse_ids(a.set_arg);
       }},
      {"--reference", "FILE",
       "table 4.3 style ranges (CSV) to check for overlaps (default: none)",
       [&](ArgReader &r) { a.reference = r.value(); }},
      {"--out", "FILE", "write the catalog of the chosen set (JSON)",
       [&](ArgReader &r) { a.out = r.value(); }},
      {"--out-set", "FILE",
       "write the catalog of --set (JSON; refused when its ranges overlap)",
       [&](ArgReader &r) { a.out_set = r.value(); }},
  };
}

int run(int argc, char **argv) {
  // Options are all checked before any file is read.
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return 0;
  const auto &table_args = a.tables;
  const TargetSetOptions &opt = a.opt;
  const std::string &set_arg = a.set_arg, &reference = a.reference,
                    &out = a.out, &out_set = a.out_set;
  const std::vector<int> &set_ids = a.set_ids;
  if (table_args.empty())
    throw UsageError("no --table given (see --help)");
  if (!out_set.empty() && set_arg.empty())
    throw UsageError("--out-set: needs --set");
  std::vector<RatioTable> tables;
  for (const auto &[camera, path] : table_args)
    tables.push_back(load_ratio_table(path, camera));
  TargetSetStats st;
  const auto cands = candidate_statistics(tables, opt, &st);
  std::printf("%d candidates, %d readings from %zu tables, %d outliers; "
              "confidence %.4g\n",
              st.candidates, st.samples, tables.size(), st.outliers,
              opt.confidence);
  print_candidates(cands, st.z);
  const SetReport chosen = choose_target_set(cands, opt);
  print_set("chosen set", chosen);
  if (!set_arg.empty())
    print_set("proposed set", evaluate_target_set(cands, set_ids));
  if (!reference.empty())
    print_reference(reference);
  if (!out.empty())
    save_catalog(catalog_for_set(cands, chosen.ids), out);
  if (!out_set.empty())
    save_catalog(catalog_for_set(cands, set_ids), out_set);
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-choose", [&] { return run(argc, argv); });
}
