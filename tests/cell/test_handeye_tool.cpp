// poscom-handeye end to end: simulated stations written as ROBOT.csv (UR
// rotation vectors) and pose JSON lines, the tool run, RESULT.json read back.
#include "poscom/cell/handeye_result.h"
#include "poscom/cell/handeye_simulation.h"
#include "poscom/cell/rotation.h"
#include "poscom/core/json_lines.h"
#include "test_env.h"

#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

using namespace poscom;

namespace {

const std::string kDir = "/tmp/poscom_handeye_" + std::to_string(getpid());

std::string tool() { return test::build_dir() + "/tools/poscom-handeye"; }

// Exit code of the command; its stdout and stderr in `out`.
int run(const std::string &args, std::string *out = nullptr) {
  const std::string log = kDir + "/log.txt";
  const int st =
      std::system((tool() + " " + args + " >" + log + " 2>&1").c_str());
  if (out) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    *out = ss.str();
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

void write_station_files(const HandEyeSim &sim, const std::string &robot,
                         const std::string &poses) {
  std::ofstream r(robot), p(poses);
  r << "frame,x_mm,y_mm,z_mm,rx,ry,rz\n";
  for (size_t i = 0; i < sim.stations.size(); ++i) {
    const auto &s = sim.stations[i];
    const auto w = rotation_to_values(RotationFormat::RotationVector,
                                      s.T_base_flange.linear());
    char row[256];
    std::snprintf(row, sizeof row, "%zu,%.5f,%.5f,%.5f,%.9f,%.9f,%.9f\n",
                  i + 10, s.T_base_flange.translation().x(),
                  s.T_base_flange.translation().y(),
                  s.T_base_flange.translation().z(), w[0], w[1], w[2]);
    r << row;
    FramePoses fp;
    TargetPose t;
    t.id = 4;
    t.T_ref_target = s.T_rig_target;
    fp.targets.push_back(t);
    p << poses_json_line(long(i + 10), -1, fp) << "\n";
  }
}

class HandEyeTool : public ::testing::Test {
protected:
  static void SetUpTestSuite() { std::system(("mkdir -p " + kDir).c_str()); }
  static void TearDownTestSuite() { std::system(("rm -rf " + kDir).c_str()); }
};

} // namespace

TEST_F(HandEyeTool, SolvesSimulatedStations) {
  HandEyeSimOptions so;
  so.outlier_stations = 2;
  const HandEyeSim sim = simulate_handeye(so);
  write_station_files(sim, kDir + "/robot.csv", kDir + "/poses.jsonl");
  std::string out;
  ASSERT_EQ(run("--setup eye-to-hand --robot " + kDir + "/robot.csv --poses " +
                    kDir +
                    "/poses.jsonl --target-id 4 --rotation rotvec "
                    "--out " +
                    kDir + "/result.json --plot " + kDir + "/plot.png",
                &out),
            0)
      << out;
  const HandEyeCalibration c = load_handeye_result(kDir + "/result.json");
  EXPECT_EQ(c.setup, HandEyeSetup::EyeToHand);
  // One seed: within 3x the 20-seed rms figures (0.040 mm, 0.012 mm).
  EXPECT_LT((c.Y.translation() - sim.Y_true.translation()).norm(), 0.12);
  EXPECT_LT((c.X.translation() - sim.X_true.translation()).norm(), 0.04);
  std::ifstream in(kDir + "/result.json");
  nlohmann::json j;
  in >> j;
  EXPECT_EQ(j["stations_used"].get<int>(), 18);
  EXPECT_EQ(j["stations_flagged"].size(), 2u);
  EXPECT_EQ(j["T_base_rig"].size(), 4u);
  EXPECT_EQ(j["T_base_rig_sigma"]["translation_mm"].size(), 3u);
  EXPECT_EQ(j["stations"].size(), 20u);
  int half = 0;
  for (const auto &s : j["stations"])
    half += s["half_turn"].get<bool>();
  EXPECT_EQ(half, 8);
  EXPECT_NE(out.find("2 flagged"), std::string::npos) << out;
  EXPECT_TRUE(std::ifstream(kDir + "/plot.png").good());
}

TEST_F(HandEyeTool, RefusesOneAxisMotion) {
  HandEyeSimOptions so;
  so.single_axis = true;
  write_station_files(simulate_handeye(so), kDir + "/r1.csv",
                      kDir + "/p1.jsonl");
  std::string out;
  EXPECT_EQ(run("--setup eye-to-hand --robot " + kDir + "/r1.csv --poses " +
                    kDir + "/p1.jsonl --rotation rotvec --out " + kDir +
                    "/r1.json",
                &out),
            1);
  EXPECT_NE(out.find("about one axis"), std::string::npos) << out;
}

TEST_F(HandEyeTool, UsageAndFiles) {
  std::string out;
  EXPECT_EQ(run("--help", &out), 0);
  for (const char *word :
       {"--robot-sigma-mm", "default: 0.03", "Example", "Exit codes",
        "--rotation", "--time-tolerance-s", "--plot"})
    EXPECT_NE(out.find(word), std::string::npos) << word;
  EXPECT_EQ(run("--bogus 1", &out), 2);
  EXPECT_NE(out.find("--bogus"), std::string::npos) << out;
  EXPECT_EQ(run("--setup sideways --robot a --poses b --out c", &out), 2);
  EXPECT_EQ(run("--setup eye-in-hand --robot a", &out), 2);
  EXPECT_EQ(run("--setup eye-in-hand --robot " + kDir +
                    "/missing.csv --poses b --out c",
                &out),
            1);
  EXPECT_NE(out.find("missing.csv"), std::string::npos) << out;
}
