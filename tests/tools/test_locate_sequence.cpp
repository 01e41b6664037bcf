// poscom-locate on a sequence of pairs: a target turning 15 deg per frame
// about its normal (and tilting) keeps its half-turn labelling with
// --continuity on (the default), and jumps by 180 deg with the fixed rule;
// the camera response estimated from a pair with seven ids names a target
// alone in the pairs after it.
#include "poscom/core/facing_pose.h"
#include "poscom/render/scene.h"
#include "test_env.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace poscom;
using nlohmann::json;

namespace {

constexpr int kId = 8;
// 24 frames of 15 deg: a whole turn (ASan: 12 frames, half a turn, which
// still crosses the rule's boundary).
const int kFrames = 24 / (test::kInstrumentedDivisor > 1 ? 2 : 1);

const std::string kDir =
    "/tmp/poscom-locate-sequence-" + std::to_string(getpid());

double deg(double d) { return d * M_PI / 180; }

// Frame k: turned 15k deg in its plane, tilted up to 20 deg about an axis
// that turns too, 800 mm in front of the left camera.
Eigen::Isometry3d true_pose(int k) {
  const double s = 2 * M_PI * k / 24;
  Eigen::Isometry3d T =
      facing_pose(Eigen::Vector3d(120 + 20 * std::sin(s), -10, 800), 15.0 * k);
  const Eigen::Vector3d axis(std::cos(s / 2), std::sin(s / 2), 0);
  T.linear() =
      Eigen::AngleAxisd(deg(20 * std::sin(s)), axis).toRotationMatrix() *
      T.linear();
  return T;
}

double angle_deg(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

// Renders the sequence once: calib.yml and left/right_NNNN.png; frame 0
// shows all seven targets when `seven_first`.
std::string render_sequence(const std::string &name, double gamma,
                            bool seven_first) {
  const std::string dir = kDir + "-" + name;
  mkdir(dir.c_str(), 0755);
  Scene scene = make_default_cell();
  scene.conditions.read_noise_dn = 1.0;
  scene.conditions.gamma = gamma;
  save_calibration(scene, dir + "/calib.yml");
  const std::vector<RenderTarget> all = scene.targets;
  RenderTarget t = all.front();
  for (const auto &c : all)
    if (c.id == kId)
      t = c;
  for (int k = 0; k < kFrames; ++k) {
    t.T_world_target = true_pose(k);
    scene.targets = {t};
    if (k == 0 && seven_first)
      scene.targets = all;
    scene.conditions.seed = uint64_t(k + 1);
    for (int v = 0; v < 2; ++v) {
      char file[64];
      std::snprintf(file, sizeof file, "/%s_%04d.png", v ? "right" : "left", k);
      EXPECT_TRUE(cv::imwrite(dir + file, render_view(scene, v).image));
    }
  }
  return dir;
}

// The pose lines of one run over all pairs of `dir`.
std::vector<json> locate(const std::string &dir, const std::string &opts) {
  std::string pairs;
  for (int k = 0; k < kFrames; ++k) {
    char names[48];
    std::snprintf(names, sizeof names, "left_%04d.png right_%04d.png", k, k);
    pairs += " " + dir + "/" + std::string(names, 13) + " " + dir + "/" +
             std::string(names + 14);
  }
  const std::string out = dir + "/poses.jsonl", err = dir + "/stderr.txt";
  const std::string cmd =
      test::build_dir() + "/tools/poscom-locate --calibration " + dir +
      "/calib.yml " + opts + pairs + " > " + out + " 2> " + err;
  const int rc = std::system(cmd.c_str());
  std::ifstream e(err);
  std::stringstream said;
  said << e.rdbuf();
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd << "\n"
                                                     << said.str();
  std::vector<json> lines;
  std::ifstream in(out);
  for (std::string line; std::getline(in, line);)
    lines.push_back(json::parse(line));
  return lines;
}

const json *pose_of(const json &line, int id) {
  for (const auto &t : line.at("targets"))
    if (t.at("id") == id)
      return &t;
  return nullptr;
}

Eigen::Matrix3d rotation(const json &t) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i)
    R(i / 3, i % 3) = t.at("rotation")[i].get<double>();
  return R;
}

struct Jumps {
  int located = 0, jumps = 0, continued = 0;
  double worst_deg = 0; // |published change - true change|
};

Jumps measure(const std::vector<json> &lines) {
  Jumps j;
  const json *prev = nullptr;
  for (int k = 0; k < int(lines.size()); ++k) {
    const json *t = pose_of(lines[k], kId);
    if (t) {
      ++j.located;
      j.continued +=
          t->at("symmetry").get<std::string>().rfind("continued:", 0) == 0;
    }
    if (t && prev) {
      const double err =
          std::abs(angle_deg(rotation(*prev), rotation(*t)) -
                   angle_deg(true_pose(k - 1).linear(), true_pose(k).linear()));
      j.worst_deg = std::max(j.worst_deg, err);
      j.jumps += err > 0.1;
    }
    prev = t;
  }
  return j;
}

} // namespace

TEST(LocateSequence, ContinuityKeepsTheLabellingOfATurningTarget) {
  const std::string dir = render_sequence("linear", 1.0, false);
  const std::vector<json> on = locate(dir, "--gamma 1 --rig north");
  const std::vector<json> off = locate(dir, "--gamma 1 --continuity off");
  ASSERT_EQ(int(on.size()), kFrames);
  ASSERT_EQ(int(off.size()), kFrames);
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_EQ(on[k].at("frame").get<int>(), k);
    EXPECT_EQ(on[k].at("rig"), "north");
    EXPECT_TRUE(off[k].at("rig").is_null());
  }
  const Jumps c = measure(on), r = measure(off);
  std::printf("[ figures  ] %d frames, 15 deg each: continuity on: %d located, "
              "%d jumps, worst %.4f deg; fixed rule: %d located, %d jumps, "
              "worst %.1f deg\n",
              kFrames, c.located, c.jumps, c.worst_deg, r.located, r.jumps,
              r.worst_deg);
  // The detector misses the target in one view of one frame (frame 3's
  // right view, found without the calibration's edge undistortion, lost
  // with it: a detector recall case); the labelling carries over that gap.
  EXPECT_GE(c.located, kFrames - 1);
  EXPECT_EQ(c.jumps, 0);
  EXPECT_LE(c.worst_deg, 0.1);
  EXPECT_EQ(c.continued, c.located - 1); // all but the first
  EXPECT_GE(r.jumps, 1);                 // the rule flips within the turn
  EXPECT_GT(r.worst_deg, 90);
}

// A video-mode camera, the response not given: the first pair's seven ids
// fix it, and the target alone in the pairs after it is named with it.
TEST(LocateSequence, TheResponseEstimateCarriesToThePairsAfter) {
  const std::string dir = render_sequence("gamma", 0.45, true);
  const std::vector<json> lines = locate(dir, "");
  ASSERT_EQ(int(lines.size()), kFrames);
  EXPECT_GE(lines[0].at("targets").size(), 6u);
  int named = 0, wrong = 0;
  for (int k = 1; k < kFrames; ++k) {
    for (const auto &t : lines[k].at("targets")) {
      named += t.at("id") == kId;
      wrong += t.at("id") != kId;
    }
  }
  std::printf("[ figures  ] response=auto: pair 0 located %zu; the target "
              "alone named in %d of %d pairs after it, %d wrong\n",
              lines[0].at("targets").size(), named, kFrames - 1, wrong);
  EXPECT_GE(named, kFrames - 2); // the same one-view miss as above
  EXPECT_EQ(wrong, 0);
}
