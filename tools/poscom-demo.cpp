// poscom-demo: true against computed target positions, as thesis table 5.1.
// Usage and exit codes: kInfo below (poscom-demo --help).
#include "cli_args.h"
#include "poscom/core/error.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

using nlohmann::json;

namespace {

const poscom::ToolInfo kInfo = {
    "poscom-demo", "TRUTH.json POSES.jsonl",
    "Compares computed target positions with the true ones, as thesis table "
    "5.1 does. TRUTH.json is poscom-render's ground truth, POSES.jsonl the "
    "poses stream of poscomjson or poscom-locate (docs/json-lines.md, "
    "\"Poses\"); other lines are skipped. Poses in the \"world\" frame are "
    "compared with the world centres, \"left-camera\" ones with the "
    "left-camera centres. Prints one row per located target and frame (mm), "
    "the per-target and overall RMS position error (mm) and the targets "
    "missed. It has no options besides --help.",
    "poscom-demo cell/truth.json poses.jsonl", ""};

struct Totals {
  double sum_sq_mm2 = 0;
  int located = 0;
  int missed = 0;
};

json read_json(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw poscom::Error(path + ": cannot open");
  try {
    return json::parse(in);
  } catch (const std::exception &e) {
    throw poscom::Error(path + ": not JSON: " + e.what());
  }
}

// Truth centres per frame and id, in the named frame.
std::map<int, std::map<int, json>> truth_centres(const json &truth,
                                                 const std::string &key) {
  std::map<int, std::map<int, json>> out;
  for (const json &f : truth.at("frames"))
    for (const json &t : f.at("targets"))
      out[f.at("frame").get<int>()][t.at("id").get<int>()] = t.at(key);
  return out;
}

void print_row(int frame, int id, const json &truth, const json &pos,
               double err) {
  std::printf("%5d %4d %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %7.3f\n", frame, id,
              truth[0].get<double>(), truth[1].get<double>(),
              truth[2].get<double>(), pos[0].get<double>(),
              pos[1].get<double>(), pos[2].get<double>(), err);
}

// One poses line against the truth of its frame.
void compare_line(const json &line, const json &truth,
                  std::map<int, Totals> &per_id) {
  const int frame = line.at("frame").get<int>();
  const std::string ref = line.value("reference", "left-camera");
  const std::string key = ref == "world" ? "center_world_mm" : "center_left_mm";
  const auto centres = truth_centres(truth, key);
  const auto it = centres.find(frame);
  if (it == centres.end())
    throw poscom::Error("poses: frame " + std::to_string(frame) +
                        ": not in the truth file");
  std::map<int, bool> seen;
  for (const json &t : line.at("targets")) {
    const int id = t.at("id").get<int>();
    const auto c = it->second.find(id);
    if (c == it->second.end())
      continue; // not a target of the cell
    const json &p = t.at("position_mm");
    double e2 = 0;
    for (int k = 0; k < 3; ++k)
      e2 += std::pow(p[k].get<double>() - (*c).second[k].get<double>(), 2);
    print_row(frame, id, c->second, p, std::sqrt(e2));
    per_id[id].sum_sq_mm2 += e2;
    per_id[id].located++;
    seen[id] = true;
  }
  for (const auto &[id, centre] : it->second)
    if (!seen.count(id))
      per_id[id].missed++;
}

void print_summary(const std::map<int, Totals> &per_id) {
  std::printf("\n%4s %8s %8s %10s\n", "id", "located", "missed", "rms_mm");
  Totals all;
  for (const auto &[id, t] : per_id) {
    std::printf("%4d %8d %8d %10.3f\n", id, t.located, t.missed,
                t.located ? std::sqrt(t.sum_sq_mm2 / t.located) : NAN);
    all.sum_sq_mm2 += t.sum_sq_mm2;
    all.located += t.located;
    all.missed += t.missed;
  }
  std::printf("\nall: %d located, %d missed, RMS position error %.3f mm\n",
              all.located, all.missed,
              all.located ? std::sqrt(all.sum_sq_mm2 / all.located) : NAN);
}

int run(int argc, char **argv) {
  std::vector<std::string> files;
  if (!poscom::parse_command_line(argc, argv, kInfo, {},
                                  [&](const auto &f) { files.push_back(f); }))
    return 0;
  if (files.size() != 2)
    throw poscom::UsageError("need TRUTH.json and POSES.jsonl (see --help)");
  const json truth = read_json(files[0]);
  std::ifstream in(files[1]);
  if (!in)
    throw poscom::Error(files[1] + ": cannot open");
  std::printf("%5s %4s %9s %9s %9s %9s %9s %9s %7s\n", "frame", "id", "true_x",
              "true_y", "true_z", "calc_x", "calc_y", "calc_z", "err_mm");
  std::map<int, Totals> per_id;
  std::string text;
  int n_lines = 0;
  while (std::getline(in, text)) {
    if (text.empty())
      continue;
    ++n_lines;
    json line;
    try {
      line = json::parse(text);
    } catch (const std::exception &e) {
      throw poscom::Error(files[1] + ": line " + std::to_string(n_lines) +
                          ": not JSON");
    }
    if (line.contains("reference")) // poses lines only
      compare_line(line, truth, per_id);
  }
  if (n_lines == 0)
    throw poscom::Error(files[1] + ": no poses lines");
  print_summary(per_id);
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return poscom::run_tool("poscom-demo", [&] { return run(argc, argv); });
}
