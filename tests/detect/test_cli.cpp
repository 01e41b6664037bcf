// tools/poscom-detect: one contract JSON line per image, errors to stderr;
// exit code 1 for an image or catalog that cannot be used, 2 for a bad
// option (poscom/core/cli_args.h).
#include "detect_scenes.h"
#include "test_env.h"

#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <sys/wait.h>

namespace poscom {
namespace {

using namespace poscom::test;

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun run(const std::string &args) {
  const std::string dir = build_dir() + "/tests/detect";
  const std::string cmd = build_dir() + "/tools/poscom-detect " + args + " >" +
                          dir + "/cli.out 2>" + dir + "/cli.err";
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::stringstream o, e;
  o << std::ifstream(dir + "/cli.out").rdbuf();
  e << std::ifstream(dir + "/cli.err").rdbuf();
  r.out = o.str();
  r.err = e.str();
  return r;
}

// Files go to the build tree only; without meson's environment the test
// fails instead of writing into the working directory.
bool have_build_dir() { return std::getenv("POSCOM_BUILD_DIR") != nullptr; }

TEST(Cli, JsonLinePerImage) {
  ASSERT_TRUE(have_build_dir()) << "run through meson test";
  std::mt19937_64 rng(77);
  Scene s = random_seven(test_camera(false), rng, 30, 1000, 1200);
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 1;
  const RenderedView v = render_view(s, 0);
  const std::string img = build_dir() + "/tests/detect/cli_seven.png";
  ASSERT_TRUE(cv::imwrite(img, v.image));
  const std::string empty = build_dir() + "/tests/detect/cli_empty.png";
  ASSERT_TRUE(cv::imwrite(empty, cv::Mat(64, 64, CV_8UC1, cv::Scalar(40))));
  const CliRun r = run(img + " " + empty);
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<nlohmann::json> docs;
  while (std::getline(lines, line))
    docs.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(docs.size(), 2u);
  EXPECT_EQ(docs[0]["frame"], 0);
  EXPECT_TRUE(docs[0]["pts_ns"].is_null());
  EXPECT_EQ(docs[0]["view"], "left");
  ASSERT_EQ(docs[0]["targets"].size(), 7u);
  std::set<int> ids;
  for (const auto &t : docs[0]["targets"]) {
    ids.insert(t["id"].get<int>());
    EXPECT_EQ(t["vertices_px"].size(), 8u);
  }
  EXPECT_EQ(ids, (std::set<int>{1, 4, 6, 8, 10, 12, 14}));
  EXPECT_EQ(docs[1]["frame"], 1);
  EXPECT_EQ(docs[1]["targets"].size(), 0u);
}

// A file that cannot be used: exit 1, a message naming it; the other images
// are still processed.
TEST(Cli, UnreadableFilesGiveCode1) {
  ASSERT_TRUE(have_build_dir()) << "run through meson test";
  CliRun r = run("/nonexistent/nothing.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/nothing.png: cannot open image file"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
  const std::string garbage = build_dir() + "/tests/detect/cli_garbage.png";
  { std::ofstream(garbage) << "not an image"; }
  const std::string empty = build_dir() + "/tests/detect/cli_empty.png";
  ASSERT_TRUE(cv::imwrite(empty, cv::Mat(64, 64, CV_8UC1, cv::Scalar(40))));
  r = run(garbage + " /nonexistent/nothing.png " + empty);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(garbage + ": not a readable image"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("/nonexistent/nothing.png"), std::string::npos) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<nlohmann::json> docs;
  while (std::getline(lines, line))
    docs.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(docs.size(), 1u) << r.out;
  EXPECT_EQ(docs[0]["frame"], 2);
  r = run("--catalog /nonexistent/cat.json " + empty);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/cat.json: cannot open catalog file"),
            std::string::npos)
      << r.err;
}

// A bad option or value: exit 2, a message naming the option, checked
// before any file is read (so also next to a missing image).
TEST(Cli, BadOptionsGiveCode2) {
  ASSERT_TRUE(have_build_dir()) << "run through meson test";
  CliRun r = run("--gamma abc x.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--gamma: 'abc' is not a number"), std::string::npos)
      << r.err;
  r = run("--frobnicate /nonexistent/nothing.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--frobnicate: unknown option"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("nothing.png"), std::string::npos) << r.err;
  r = run("/nonexistent/nothing.png --white");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--white: needs a value"), std::string::npos) << r.err;
  r = run("--gamma 0 /nonexistent/nothing.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("response.gamma"), std::string::npos) << r.err;
  r = run("--black 100 --white 50 --catalog /nonexistent/cat.json x.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("white_level_dn"), std::string::npos) << r.err;
  r = run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage:"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run("--help");
  EXPECT_EQ(r.code, 0);
}

} // namespace
} // namespace poscom
