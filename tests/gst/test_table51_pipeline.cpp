// Issue 13: the DLT model everywhere a pinhole model works. Thesis table
// 5.1's flow through the tools (poscom-table51 renders the calibration
// poses and the six cases, poscom-calibrate --model dlt fits the file),
// then the cases through a gst-launch-1.0 pipeline given that file in
// poscomdetect (edges straightened through the DLT's lens) and
// poscomlocate: all six positions located, in the calibration's world.
#include "gst_fixture.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

using namespace poscom::test;
using nlohmann::json;

namespace {

/// Run argv in cwd; exit status, stdout and stderr printed on failure.
int run(const std::vector<std::string> &argv, const std::string &cwd) {
  std::vector<gchar *> args;
  for (const auto &a : argv)
    args.push_back(const_cast<gchar *>(a.c_str()));
  args.push_back(nullptr);
  gchar *sout = nullptr, *serr = nullptr;
  gint status = -1;
  GError *err = nullptr;
  const gboolean ok =
      g_spawn_sync(cwd.c_str(), args.data(), nullptr, G_SPAWN_SEARCH_PATH,
                   nullptr, nullptr, &sout, &serr, &status, &err);
  if (!ok) {
    ADD_FAILURE() << argv[0] << ": " << err->message;
    g_error_free(err);
    return -1;
  }
  const bool fine = g_spawn_check_wait_status(status, nullptr);
  if (!fine)
    std::fprintf(stderr, "%s failed:\n%s\n%s\n", argv[0].c_str(), sout, serr);
  g_free(sout);
  g_free(serr);
  return fine ? 0 : 1;
}

std::string tool(const std::string &name) {
  return build_dir() + "/tools/" + name;
}

std::vector<json> read_lines(const std::string &path) {
  std::ifstream in(path);
  std::vector<json> out;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty())
      out.push_back(json::parse(line));
  return out;
}

// The six true positions of the table (the CSV's true x y z columns).
std::vector<Eigen::Vector3d> table_positions() {
  std::ifstream in(thesis_data("table_5_1_positions.csv"));
  std::vector<Eigen::Vector3d> out;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    if (!header) {
      header = true;
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    double v[4];
    for (double &x : v) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    out.emplace_back(v[1], v[2], v[3]);
  }
  return out;
}

} // namespace

TEST(Table51Pipeline, DltFileLocatesAllSixCases) {
  gst_setup();
  const std::string dir = temp_dir("table51-dlt");
  ASSERT_EQ(run({tool("poscom-table51"), "--correspondences-out", "corr.csv",
                 "--frames-out", "cases"},
                dir),
            0);
  const auto truth = table_positions();
  ASSERT_EQ(truth.size(), 6u);
  // The thesis's cubic (poscom-calibrate's default) and the Brown lens.
  for (const char *lens : {"polynomial", "brown"}) {
    const std::string calib = std::string("dlt-") + lens + ".yml";
    ASSERT_EQ(
        run({tool("poscom-calibrate"), "--model", "dlt", "--lens", lens,
             "--width", "768", "--height", "494", "--out", calib, "corr.csv"},
            dir),
        0);
    const std::string poses = std::string("poses-") + lens + ".jsonl";
    std::string line;
    for (const char *view : {"left", "right"})
      line += std::string("multifilesrc location=cases/") + view +
              "_%04d.png stop-index=5 caps=image/png,framerate=10/1 ! pngdec "
              "! videoconvert ! video/x-raw,format=GRAY8 ! poscomdetect view=" +
              view + " response=fixed calibration=" + calib + " ! s.sink_" +
              (view[0] == 'l' ? "0 " : "1 ");
    line += "poscomstereo name=s ! poscomlocate calibration=" + calib +
            " ! poscomjson ! filesink location=" + poses;
    std::vector<std::string> argv = {"gst-launch-1.0", "-q"};
    std::istringstream words(line);
    for (std::string w; words >> w;)
      argv.push_back(w);
    ASSERT_EQ(run(argv, dir), 0) << line;
    const auto lines = read_lines(dir + "/" + poses);
    ASSERT_EQ(lines.size(), 6u) << lens;
    double ss = 0, worst = 0;
    int located = 0;
    for (int f = 0; f < 6; ++f) {
      const json &p = lines[f];
      EXPECT_EQ(p["frame"], f);
      EXPECT_EQ(p["reference"], "world");
      if (p["targets"].size() != 1u) {
        ADD_FAILURE() << lens << " case " << f + 1 << ": "
                      << p["targets"].size() << " targets";
        continue;
      }
      const json &t = p["targets"][0];
      EXPECT_EQ(t["id"], 1);
      const Eigen::Vector3d at(t["position_mm"][0], t["position_mm"][1],
                               t["position_mm"][2]);
      const double e = (at - truth[f]).norm();
      ss += e * e;
      worst = std::max(worst, e);
      ++located;
    }
    std::printf("[ figures  ] table 5.1 through gst-launch-1.0 with "
                "poscom-calibrate --model dlt --lens %s: %d of 6 located, "
                "rms %.4f mm, worst %.4f mm\n",
                lens, located, std::sqrt(ss / std::max(1, located)), worst);
    EXPECT_EQ(located, 6) << lens;
    // Measured worst 0.019 mm (polynomial) and 0.018 mm (brown), rms 0.013
    // both; the library's own table 5.1 run (no lens in the detector) is at
    // 0.007 mm rms.
    EXPECT_LT(worst, 0.05) << lens;
  }
}
