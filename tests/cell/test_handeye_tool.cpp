// poscom-handeye end to end: simulated stations written as ROBOT.csv (UR
// rotation vectors) and pose JSON lines, the tool run, RESULT.json read back.
#include "poscom/cell/handeye_result.h"
#include "poscom/cell/handeye_simulation.h"
#include "poscom/cell/rotation.h"
#include "poscom/core/json_lines.h"
#include "poscom/render/scene.h"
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

// The station's vertices as the detector reports them: in the labelling the
// pixels have (a station in the other labelling lists them turned).
void write_detections(std::ofstream &d, long frame, const Station &s) {
  for (int view = 0; view < 2; ++view) {
    ViewDetections v;
    v.image_width = 1280;
    v.image_height = 1024;
    TargetDetection t;
    t.id = 4;
    t.ratio = 0.5;
    t.score = 1;
    const auto &px = view ? s.views.px_right : s.views.px_left;
    for (int i = 0; i < 8; ++i)
      t.vertices_px[i] = px[i];
    v.targets.push_back(t);
    d << detections_json_line(frame, -1, view ? "right" : "left", v) << "\n";
  }
}

void write_station_files(const HandEyeSim &sim, const std::string &robot,
                         const std::string &poses,
                         const std::string &detections = "") {
  std::ofstream r(robot), p(poses);
  std::ofstream d;
  if (!detections.empty())
    d.open(detections);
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
    t.covariance = s.rig_covariance;
    fp.targets.push_back(t);
    p << poses_json_line(long(i + 10), -1, fp) << "\n";
    if (d.is_open())
      write_detections(d, long(i + 10), s);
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

// The rig measured the vertices (0.03 px): pose lines with their
// covariance, the detection lines of both views and the rig's calibration;
// the tool solves on the vertices' reprojection.
TEST_F(HandEyeTool, SolvesOnTheReprojection) {
  HandEyeSimOptions so;
  so.vertex_sigma_px = 0.03;
  so.outlier_stations = 1;
  const HandEyeSim sim = simulate_handeye(so);
  write_station_files(sim, kDir + "/rv.csv", kDir + "/pv.jsonl",
                      kDir + "/dv.jsonl");
  save_calibration(make_default_cell(), kDir + "/calib.yml");
  const std::string common = "--setup eye-to-hand --robot " + kDir +
                             "/rv.csv --poses " + kDir +
                             "/pv.jsonl --target-id 4 --rotation rotvec ";
  std::string out;
  ASSERT_EQ(run(common + "--calibration " + kDir + "/calib.yml --detections " +
                    kDir + "/dv.jsonl --out " + kDir + "/rp.json",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("solved on the vertices' reprojection"), std::string::npos)
      << out;
  std::ifstream in(kDir + "/rp.json");
  nlohmann::json j;
  in >> j;
  EXPECT_EQ(j["mode"], "reprojection");
  EXPECT_EQ(j["stations_used"].get<int>(), 19);
  // The pooled noise per coordinate: 0.03 / sqrt(2) = 0.0212 px.
  EXPECT_NEAR(j["noise"]["pixel_sigma_px"].get<double>(), 0.0212, 0.004);
  EXPECT_LT(j["rms_reprojection_px"].get<double>(), 0.05);
  for (const auto &st : j["stations"])
    EXPECT_TRUE(st["reprojection_px"].is_number());
  const HandEyeCalibration c = load_handeye_result(kDir + "/rp.json");
  // One seed: within 3x the 100-seed rms figures (0.038 mm, 0.012 mm).
  EXPECT_LT((c.Y.translation() - sim.Y_true.translation()).norm(), 0.12);
  EXPECT_LT((c.X.translation() - sim.X_true.translation()).norm(), 0.04);

  // The same stations on their poses: weighted by the lines' covariance.
  ASSERT_EQ(run(common + "--out " + kDir + "/rq.json", &out), 0) << out;
  std::ifstream in2(kDir + "/rq.json");
  nlohmann::json q;
  in2 >> q;
  EXPECT_EQ(q["mode"], "poses");
  EXPECT_EQ(q["noise"]["stations_with_pose_covariance"], 20);
  EXPECT_EQ(q["stations_used"].get<int>(), 19);

  // Detections that are not those of the pose lines are refused.
  EXPECT_EQ(run(common + "--calibration " + kDir + "/calib.yml --detections " +
                    kDir + "/pv.jsonl --out " + kDir + "/rx.json",
                &out),
            1);
  EXPECT_NE(out.find("pv.jsonl"), std::string::npos) << out;
  EXPECT_EQ(run(common + "--calibration " + kDir + "/calib.yml --out " + kDir +
                    "/rx.json",
                &out),
            2);
  EXPECT_EQ(run(common + "--catalog c.json --out " + kDir + "/rx.json", &out),
            2);
  EXPECT_NE(out.find("reprojection mode"), std::string::npos) << out;
  // A line with the target twice: which one rides on the flange is unknown.
  {
    std::ifstream in3(kDir + "/pv.jsonl");
    std::string first;
    std::getline(in3, first);
    nlohmann::json l = nlohmann::json::parse(first);
    l["targets"].push_back(l["targets"][0]);
    std::ofstream dup(kDir + "/pdup.jsonl");
    dup << l.dump() << "\n";
  }
  EXPECT_EQ(run("--setup eye-to-hand --robot " + kDir + "/rv.csv --poses " +
                    kDir +
                    "/pdup.jsonl --target-id 4 --rotation rotvec --out " +
                    kDir + "/rx.json",
                &out),
            1);
  EXPECT_NE(out.find("target 4 twice"), std::string::npos) << out;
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
