// tools/poscom-detect: one contract JSON line per image, errors to stderr;
// exit code 1 for an image or catalog that cannot be used, 2 for a bad
// option (tools/common/cli_args.h).
#include "detect_scenes.h"
#include "test_env.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
  EXPECT_EQ(docs[0]["schema_version"], 1);
  EXPECT_EQ(docs[0]["frame"], 0); // no number in the name: the index
  EXPECT_TRUE(docs[0]["pts_ns"].is_null());
  EXPECT_TRUE(docs[0]["capture_utc"].is_null());
  EXPECT_EQ(docs[0]["source"], img);
  EXPECT_EQ(docs[0]["view"], "left");
  // The header comes first, in the documented order.
  const auto first =
      nlohmann::ordered_json::parse(r.out.substr(0, r.out.find('\n')));
  std::vector<std::string> keys;
  for (auto it = first.begin(); it != first.end(); ++it)
    keys.push_back(it.key());
  ASSERT_GE(keys.size(), 5u);
  EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + 5),
            (std::vector<std::string>{"schema_version", "frame", "pts_ns",
                                      "capture_utc", "source"}));
  ASSERT_EQ(docs[0]["targets"].size(), 7u);
  std::set<int> ids;
  for (const auto &t : docs[0]["targets"]) {
    ids.insert(t["id"].get<int>());
    EXPECT_EQ(t["vertices_px"].size(), 8u);
  }
  EXPECT_EQ(ids, (std::set<int>{1, 4, 6, 8, 10, 12, 14}));
  EXPECT_EQ(docs[1]["frame"], 1);
  EXPECT_EQ(docs[1]["source"], empty);
  EXPECT_EQ(docs[1]["targets"].size(), 0u);
}

// "frame" is the number in the file name (not the folder's), else the
// argument index; "view" is --view.
TEST(Cli, FrameFromFileNameAndView) {
  ASSERT_TRUE(have_build_dir()) << "run through meson test";
  const std::string dir = build_dir() + "/tests/detect/run3";
  std::filesystem::create_directories(dir);
  const cv::Mat plain(64, 64, CV_8UC1, cv::Scalar(40));
  for (const char *name : {"right_0007.png", "right.png", "cam2_frame12.png"})
    ASSERT_TRUE(cv::imwrite(dir + "/" + name, plain));
  const CliRun r = run("--view right " + dir + "/right_0007.png " + dir +
                       "/right.png " + dir + "/cam2_frame12.png");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<nlohmann::json> docs;
  while (std::getline(lines, line))
    docs.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(docs.size(), 3u);
  EXPECT_EQ(docs[0]["frame"], 7);
  EXPECT_EQ(docs[1]["frame"], 1); // "run3" is the folder: the index
  EXPECT_EQ(docs[2]["frame"], 12);
  for (const auto &d : docs)
    EXPECT_EQ(d["view"], "right");
  EXPECT_EQ(docs[2]["source"], dir + "/cam2_frame12.png");
  const CliRun bad = run("--view middle " + dir + "/right.png");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--view: 'middle' is not left or right"),
            std::string::npos)
      << bad.err;
}

// Mean distance (px) of each detected vertex to the nearest true vertex of
// the same target, and the number of vertices compared.
std::pair<double, int> vertex_error(const std::string &lines_text,
                                    const std::vector<TargetTruth> &truth) {
  double sum = 0;
  int n = 0;
  const auto line =
      nlohmann::json::parse(lines_text.substr(0, lines_text.find('\n')));
  for (const auto &t : line["targets"])
    for (const TargetTruth &tt : truth) {
      if (tt.id != t["id"].get<int>())
        continue;
      for (const auto &v : t["vertices_px"]) {
        double best = 1e9;
        for (const auto &w : tt.vertices_px)
          best = std::min(best, std::hypot(v[0].get<double>() - w.x(),
                                           v[1].get<double>() - w.y()));
        sum += best;
        ++n;
      }
    }
  return {n ? sum / n : 1e9, n};
}

// --calibration undistorts the edges with the --view camera's intrinsics,
// as poscomdetect's calibration property does. The right camera of this
// rig has strong barrel distortion (k1 -0.25), the left none: with the
// right camera's intrinsics the vertices land on the truth, with the left
// camera's (no undistortion) the bent edges move them.
TEST(Cli, CalibrationUndistortsWithTheViewsCamera) {
  ASSERT_TRUE(have_build_dir()) << "run through meson test";
  std::mt19937_64 rng(5);
  PinholeCamera strong = test_camera(false);
  strong.D << -0.25, 0.08, 0, 0, 0;
  Scene s = random_seven(strong, rng, 20, 600, 700);
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 1;
  RenderCamera left;
  left.intrinsics = test_camera(false);
  left.T_cam_world.translation() = Eigen::Vector3d(100, 0, 0);
  s.cameras = {left, s.cameras[0]};
  const RenderedView v = render_view(s, 1);
  const std::string dir = build_dir() + "/tests/detect";
  const std::string image = dir + "/cli_right_0003.png";
  const std::string calib = dir + "/cli_calib.yml";
  ASSERT_TRUE(cv::imwrite(image, v.image));
  save_calibration(s, calib);
  const CliRun right = run("--view right --calibration " + calib + " " + image);
  const CliRun wrong = run("--view left --calibration " + calib + " " + image);
  ASSERT_EQ(right.code, 0) << right.err;
  ASSERT_EQ(wrong.code, 0) << wrong.err;
  EXPECT_EQ(nlohmann::json::parse(right.out)["frame"], 3);
  const auto [right_px, right_n] = vertex_error(right.out, v.truth);
  const auto [wrong_px, wrong_n] = vertex_error(wrong.out, v.truth);
  std::printf("k1 -0.25: mean vertex error %.3f px with the right camera's "
              "intrinsics (%d vertices), %.3f px with the left's (%d)\n",
              right_px, right_n, wrong_px, wrong_n);
  EXPECT_GE(right_n, 48); // at least six of the seven targets
  EXPECT_LT(right_px, 0.1);
  EXPECT_GT(wrong_px, 2 * right_px);
  // Without the calibration each target's radial term straightens its
  // edges, and the tool says once that a calibration would do it exactly.
  const CliRun none = run(image);
  ASSERT_EQ(none.code, 0) << none.err;
  const auto [none_px, none_n] = vertex_error(none.out, v.truth);
  std::printf("k1 -0.25 without intrinsics: mean vertex error %.3f px (%d "
              "vertices)\n",
              none_px, none_n);
  const std::string hint = "edges the lens bends";
  EXPECT_NE(none.err.find(hint), std::string::npos) << none.err;
  EXPECT_EQ(right.err.find(hint), std::string::npos) << right.err;
  // An image of another size than the calibrated one names both sizes.
  const std::string small = dir + "/cli_empty.png";
  ASSERT_TRUE(cv::imwrite(small, cv::Mat(64, 64, CV_8UC1, cv::Scalar(40))));
  const CliRun size = run("--calibration " + calib + " " + small);
  EXPECT_EQ(size.code, 1);
  EXPECT_NE(size.err.find("image size 64x64 differs"), std::string::npos)
      << size.err;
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
  EXPECT_EQ(r.err, "poscom-detect: no IMAGE given (see --help)\n");
  EXPECT_TRUE(r.out.empty());
  r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--calibration FILE"), std::string::npos) << r.out;
}

} // namespace
} // namespace poscom
