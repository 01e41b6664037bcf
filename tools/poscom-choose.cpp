// poscom-choose: choose the largest set of targets whose brightness ratio
// ranges cannot be confused, from measured ratio tables (thesis tables
// 4.1 / 4.2), and report any set a user proposes.
#include "poscom/core/catalog.h"
#include "poscom/core/cli_args.h"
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

const char *kUsage =
    R"(usage: poscom-choose --table [CAMERA=]FILE [--table ...] [options]

Tables: CSV, '#' comments, header "condition,t1,t2,...", one row per
measurement condition, one column per candidate target (thesis 4.1/4.2).

Rule: each candidate's readings are pooled over all cameras and conditions;
readings beyond --outlier-sigmas robust sigmas (1.4826 MAD) of the median are
reported and left out; the range is mean +- max(z*stddev, largest deviation),
z the two-sided z of --confidence; the chosen set is the largest with
pairwise disjoint ranges (ties: largest worst separation).

options:
  --confidence C        in (0,1), default 0.999
  --outlier-sigmas S    default 5
  --min-separation S    adjacent separation demanded, sigmas (default 0)
  --set 1,4,6,...       also report this set
  --reference FILE      table 4.3 style ranges to check for overlaps
  --out FILE            catalog of the chosen set (JSON)
  --out-set FILE        catalog of --set (refused when its ranges overlap)
)";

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

int run(int argc, char **argv) {
  // Options are all checked before any file is read.
  std::vector<std::pair<std::string, std::string>> table_args; // camera, path
  TargetSetOptions opt;
  std::string set_arg, reference, out, out_set;
  std::vector<int> set_ids;
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      std::cout << kUsage;
      return 0;
    } else if (args.is("--table")) {
      const std::string v = args.value();
      const auto eq = v.find('=');
      table_args.emplace_back(eq == std::string::npos
                                  ? "camera" +
                                        std::to_string(table_args.size() + 1)
                                  : v.substr(0, eq),
                              eq == std::string::npos ? v : v.substr(eq + 1));
    } else if (args.is("--confidence")) {
      const std::string v = args.value();
      opt.confidence = parse_double_arg("--confidence", v);
      if (!(opt.confidence > 0 && opt.confidence < 1))
        throw UsageError("--confidence: " + v + " is not in (0, 1)");
    } else if (args.is("--outlier-sigmas")) {
      opt.outlier_robust_sigmas = args.number();
      if (!(opt.outlier_robust_sigmas > 0))
        throw UsageError("--outlier-sigmas: must be > 0");
    } else if (args.is("--min-separation")) {
      opt.min_separation_sigmas = args.number();
      if (opt.min_separation_sigmas < 0)
        throw UsageError("--min-separation: must be >= 0");
    } else if (args.is("--set")) {
      set_arg = args.value();
      set_ids = parse_ids(set_arg);
    } else if (args.is("--reference")) {
      reference = args.value();
    } else if (args.is("--out")) {
      out = args.value();
    } else if (args.is("--out-set")) {
      out_set = args.value();
    } else {
      args.unknown();
    }
  }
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
