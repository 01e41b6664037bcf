// poscom-fuse as a user runs it: rigs' recorded files, and live through a
// real mosquitto on a localhost port (started and stopped here), the rigs'
// lines made from rendered rigs watching one cell.
#include "cell/fuse_process.h"
#include "cell/fusion_fixture.h"
#include "gst/mqtt_fixture.h"
#include "poscom/core/json_lines.h"
#include "test_env.h"

#include <chrono>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

using namespace poscom;
using nlohmann::json;

namespace {

constexpr int64_t kMs = 1000000;

using test::fuse_exe;
using test::FuseProcess;
using test::read_all;

std::string tmp_dir() {
  const std::string d = test::build_dir() + "/tests/cell/fuse_tmp";
  std::filesystem::create_directories(d);
  return d;
}

std::vector<json> json_lines(const std::string &text) {
  std::vector<json> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty())
      out.push_back(json::parse(l));
  return out;
}

int run(const std::string &args, std::string *err = nullptr) {
  const std::string e = tmp_dir() + "/err.txt";
  const int rc = std::system((fuse_exe() + " " + args + " 2>" + e).c_str());
  if (err)
    *err = read_all(e);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Rendered once: rigs a, b, c (yaw -15, 0, +15 deg) and rig c with its
// placement 2 mm off.
struct Rigs {
  FramePoses a, b, c, c_shifted;
};
const Rigs &rigs() {
  static const Rigs r = [] {
    Rigs r;
    r.a = test::locate_rig(test::rig_scene(-15, 7), "rig-a");
    r.b = test::locate_rig(test::rig_scene(0, 8), "rig-b");
    r.c = test::locate_rig(test::rig_scene(15, 9), "rig-c");
    r.c_shifted =
        test::locate_rig(test::rig_scene(15, 9), "rig-c", {2.0, 0, 0});
    return r;
  }();
  return r;
}

std::string line(const FramePoses &p, int64_t frame, int64_t utc_ns) {
  LineStamp s;
  s.frame = frame;
  s.capture_utc_ns = utc_ns;
  return poses_json_line(s, p);
}

int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// 20 frames at 60 fps of each rig into its own file; rig k's camera runs
// 3k ms late.
std::vector<std::string>
write_files(const std::vector<const FramePoses *> &rs) {
  const int64_t t0 = 1797000000LL * 1000000000LL;
  std::vector<std::string> paths;
  for (size_t k = 0; k < rs.size(); ++k) {
    paths.push_back(tmp_dir() + "/" + rs[k]->rig + ".jsonl");
    std::ofstream out(paths.back());
    for (int f = 0; f < 20; ++f)
      out << line(*rs[k], f, t0 + f * 16667 * 1000 + int64_t(k) * 3 * kMs)
          << "\n";
  }
  return paths;
}

TEST(FuseTool, FilesOfThreeRigsOneShifted) {
  const Rigs &r = rigs();
  const auto paths = write_files({&r.a, &r.b, &r.c_shifted});
  const std::string out = tmp_dir() + "/fused.jsonl";
  std::string err;
  ASSERT_EQ(run("--input " + paths[0] + " --input " + paths[1] + " --input " +
                    paths[2] + " --out " + out,
                &err),
            0)
      << err;
  std::printf("%s", err.c_str());
  const auto lines = json_lines(read_all(out));
  ASSERT_EQ(lines.size(), 20u);
  int left_out = 0, fused = 0;
  for (const json &l : lines) {
    EXPECT_EQ(l["rig"], "fused");
    EXPECT_EQ(l["reference"], "world");
    EXPECT_EQ(l["rigs"].size(), 3u);
    for (const json &t : l["targets"]) {
      if (t["rigs"].size() + t.value("left_out", json::array()).size() < 3)
        continue;
      ++fused;
      left_out += t.value("left_out", json::array()) == json({"rig-c"});
      EXPECT_TRUE(t["consistent"].get<bool>());
    }
  }
  EXPECT_GE(fused, 20 * 5);
  EXPECT_EQ(left_out, fused);
  EXPECT_NE(err.find("rig 'rig-c' disagrees with the others"),
            std::string::npos);
  EXPECT_NE(err.find("60 lines from 3 rigs -> 20 instants fused"),
            std::string::npos);
}

TEST(FuseTool, FileAndCommandLineErrors) {
  const std::string d = tmp_dir();
  std::string err;
  std::ofstream(d + "/det.jsonl")
      << R"({"schema_version":1,"frame":0,"view":"left","targets":[]})"
      << "\n";
  EXPECT_EQ(run("--input " + d + "/det.jsonl", &err), 1);
  EXPECT_NE(err.find("no pose line"), std::string::npos) << err;
  std::ofstream(d + "/nostamp.jsonl") << line(rigs().a, 0, -1) << "\n";
  EXPECT_EQ(run("--input " + d + "/nostamp.jsonl", &err), 1);
  EXPECT_NE(err.find("capture_utc is null"), std::string::npos) << err;
  EXPECT_EQ(run("--input " + d + "/nostamp.jsonl --port 1883", &err), 2);
  EXPECT_EQ(run("--max-wait-ms -1", &err), 2);
  EXPECT_NE(err.find("--max-wait-ms"), std::string::npos) << err;
  EXPECT_EQ(run("--name 'a/b'", &err), 2);
  const int port = test::free_port();
  EXPECT_EQ(run("--port " + std::to_string(port), &err), 1);
  EXPECT_NE(
      err.find("cannot reach the broker at localhost:" + std::to_string(port)),
      std::string::npos)
      << err;
}

// A rig placed in its own camera frame, not the cell's: its lines are not
// fused, and the summary says how to place it.
TEST(FuseTool, RigInAnotherFrameIsNotFused) {
  FramePoses own = rigs().b;
  own.reference = "left-camera";
  const auto paths = write_files({&rigs().a, &own});
  std::string err;
  const std::string out = tmp_dir() + "/fused-frame.jsonl";
  ASSERT_EQ(
      run("--input " + paths[0] + " --input " + paths[1] + " --out " + out,
          &err),
      0)
      << err;
  EXPECT_NE(err.find("20 in another frame"), std::string::npos) << err;
  EXPECT_NE(err.find("not in the 'world' frame"), std::string::npos) << err;
  for (const json &j : json_lines(read_all(out)))
    EXPECT_EQ(j["rigs"], json({"rig-a"}));
}

// A broker that wants a password: the wrong one ends poscom-fuse with exit
// code 1 and the broker's refusal (it would otherwise retry for ever).
TEST(FuseTool, RefusedCredentialsAreAnError) {
  const std::string d = tmp_dir();
  const std::string pw = d + "/passwords";
  const std::string cmd = test::find_program("mosquitto_passwd") + " -b -c " +
                          pw + " cell secret > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const int port = test::free_port();
  test::Broker broker(d, port,
                      "allow_anonymous false\npassword_file " + pw + "\n");
  const std::string at = "--port " + std::to_string(port) + " --username cell ";
  std::string err;
  EXPECT_EQ(run(at + "--password wrong --duration-s 5", &err), 1);
  EXPECT_NE(err.find("refused the connection"), std::string::npos) << err;
  EXPECT_EQ(run(at + "--password secret --duration-s 0.3", &err), 0) << err;
  EXPECT_NE(err.find("subscribed to poscom/+/poses"), std::string::npos) << err;
}

// Three rigs at 60 fps for 2 s through mosquitto at QoS 1: every instant
// fused with all three rigs, the shifted rig reported on the bus.
TEST(FuseTool, LiveThroughTheBroker) {
  const std::string d = tmp_dir();
  const int port = test::free_port();
  test::Broker broker(d, port);
  test::Subscriber sub(port, "poscom/fused/#");
  ASSERT_TRUE(sub.wait_subscribed(std::chrono::seconds(5)));
  const int frames = 120;
  FuseProcess fuse(
      // A wait of 2 s: under the sanitizers on a loaded machine one line
      // in 360 came more than the default 50 ms after its instant, and
      // with a build beside it two came more than 500 ms late. Every line
      // comes, so the wait costs nothing when the machine keeps up.
      {"--port", std::to_string(port), "--count", std::to_string(frames),
       "--max-wait-ms", "2000"},
      d + "/fuse.log");
  ASSERT_TRUE(fuse.wait_subscribed(std::chrono::seconds(10)))
      << read_all(d + "/fuse.log");
  const Rigs &r = rigs();
  {
    test::Publisher pub(port);
    const auto start = std::chrono::steady_clock::now();
    const int64_t start_utc_ns = utc_now_ns();
    for (int f = 0; f < frames; ++f) {
      std::this_thread::sleep_until(start +
                                    std::chrono::microseconds(16667) * f);
      // Cameras capture on their clock even when this thread wakes late (a
      // loaded machine): stamped at arrival, two frames could fall within
      // the 8 ms tolerance and be one instant.
      const int64_t t = start_utc_ns + int64_t(f) * 16667 * 1000;
      for (const FramePoses *p : {&r.a, &r.b, &r.c_shifted})
        ASSERT_TRUE(pub.publish("poscom/" + p->rig + "/poses", line(*p, f, t)));
    }
    EXPECT_EQ(fuse.wait_exit(std::chrono::seconds(20)), 0)
        << read_all(d + "/fuse.log");
  }
  const std::string log = read_all(d + "/fuse.log");
  std::printf("%s", log.c_str());
  EXPECT_EQ(sub.wait_count("poscom/fused/poses", size_t(frames),
                           std::chrono::seconds(5)),
            size_t(frames));
  int all_rigs = 0;
  bool rig_c_reported = false;
  std::set<int> fused_ids;
  std::map<int, json> retained; // the last line of each target's topic
  const std::string target_topic = "poscom/fused/targets/";
  for (const auto &[topic, payload] : sub.messages()) {
    const json j = json::parse(payload);
    if (topic == "poscom/fused/poses") {
      all_rigs += j["rigs"].size() == 3;
      for (const json &t : j["targets"])
        fused_ids.insert(t["id"].get<int>());
    }
    if (topic == "poscom/fused/rigs/rig-c")
      rig_c_reported = j["state"] == "disagrees";
    if (topic.rfind(target_topic, 0) == 0)
      retained[std::stoi(topic.substr(target_topic.size()))] = j;
  }
  EXPECT_EQ(all_rigs, frames);
  EXPECT_TRUE(rig_c_reported);
  // Every fused target has its topic, holding it alone, of the last instant.
  EXPECT_GE(fused_ids.size(), 7u);
  EXPECT_EQ(retained.size(), fused_ids.size());
  for (const auto &[id, j] : retained) {
    ASSERT_EQ(j["targets"].size(), 1u) << id;
    EXPECT_EQ(j["targets"][0]["id"], id);
    EXPECT_EQ(j["frame"], frames - 1) << id;
  }
  EXPECT_NE(log.find(std::to_string(3 * frames) + " lines from 3 rigs"),
            std::string::npos);
}

} // namespace
