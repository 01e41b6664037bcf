// truth_json, the calibration file and the poscom-render tool end to end.
#include "test_env.h"

#include "poscom/core/error.h"
#include "poscom/render/scene.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

namespace poscom {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

fs::path temp_dir(const std::string &name) {
  const fs::path p =
      fs::temp_directory_path() /
      ("poscom-render-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(TruthJson, HoldsPosesVerticesAndProjections) {
  const Scene s = make_default_cell();
  const json doc = json::parse(truth_json(s, 5));
  EXPECT_EQ(doc.at("frame"), 5);
  ASSERT_EQ(doc.at("targets").size(), 7u);
  const auto truth_right = project_truth(s, 1);
  for (size_t i = 0; i < 7; ++i) {
    const json &t = doc["targets"][i];
    EXPECT_EQ(t.at("id"), s.targets[i].id);
    EXPECT_DOUBLE_EQ(t.at("ratio").get<double>(), s.targets[i].ratio);
    const auto verts = s.targets[i].geometry.vertices_mm();
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d w = s.targets[i].T_world_target * verts[k];
      for (int a = 0; a < 3; ++a) {
        EXPECT_DOUBLE_EQ(t["vertices_world_mm"][k][a].get<double>(), w[a]);
        EXPECT_DOUBLE_EQ(t["vertices_left_mm"][k][a].get<double>(),
                         w[a]); // world = left
      }
      EXPECT_DOUBLE_EQ(t["views"]["right"]["vertices_px"][k][0].get<double>(),
                       truth_right[i].vertices_px[k].x());
    }
    EXPECT_TRUE(t["views"]["left"]["in_view"].get<bool>());
    EXPECT_DOUBLE_EQ(t["T_world_target"][2][3].get<double>(),
                     s.targets[i].T_world_target.translation().z());
  }
  EXPECT_NEAR(doc["stereo"]["T"][0].get<double>(),
              right_from_left(s).translation().x(), 1e-12);
}

TEST(Calibration, FileReadsBackWithCvFileStorage) {
  const Scene s = make_default_cell();
  const fs::path dir = temp_dir("calib");
  const std::string path = (dir / "calib.yml").string();
  save_calibration(s, path);
  cv::FileStorage f(path, cv::FileStorage::READ);
  ASSERT_TRUE(f.isOpened());
  EXPECT_EQ(std::string(f["model"]), "pinhole");
  EXPECT_EQ(int(f["image_width"]), 1280);
  EXPECT_EQ(int(f["image_height"]), 1024);
  cv::Mat K1, D1, K2, D2, R, T;
  f["K1"] >> K1;
  f["D1"] >> D1;
  f["K2"] >> K2;
  f["D2"] >> D2;
  f["R"] >> R;
  f["T"] >> T;
  Eigen::Matrix3d k1, k2, r;
  cv::cv2eigen(K1, k1);
  cv::cv2eigen(K2, k2);
  cv::cv2eigen(R, r);
  EXPECT_TRUE(k1.isApprox(s.cameras[0].intrinsics.K, 1e-15));
  EXPECT_TRUE(k2.isApprox(s.cameras[1].intrinsics.K, 1e-15));
  EXPECT_EQ(D1.total(), 5u);
  EXPECT_DOUBLE_EQ(D2.at<double>(0), s.cameras[1].intrinsics.D[0]);
  EXPECT_TRUE(r.isApprox(right_from_left(s).linear(), 1e-15));
  EXPECT_NEAR(cv::norm(T), 300, 1e-9); // baseline in mm
  // X_right = R X_left + T: a world point projects the same through both.
  const Eigen::Vector3d X(50, -30, 1000);
  Eigen::Vector3d t;
  cv::cv2eigen(T, t);
  const auto direct =
      s.cameras[1].intrinsics.project(s.cameras[1].T_cam_world * X);
  const auto via = s.cameras[1].intrinsics.project(r * X + t);
  EXPECT_NEAR((*direct - *via).norm(), 0, 1e-9);
  fs::remove_all(dir);
  EXPECT_THROW(save_calibration(s, "/nonexistent-dir/x/calib.yml"), Error);
}

std::string tool() { return test::build_dir() + "/tools/poscom-render"; }

int run(const std::string &args) {
  const int rc =
      std::system((tool() + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(Tool, WritesFramesTruthAndCalibration) {
  ASSERT_TRUE(fs::exists(tool())) << tool() << " not built";
  const fs::path dir = temp_dir("tool");
  ASSERT_EQ(run("--out " + dir.string() +
                " --frames 2 --seed 3 --bit-depth 16 --size 640x512"),
            0);
  for (const char *f : {"left_0000.png", "right_0000.png", "left_0001.png",
                        "right_0001.png", "truth.json", "calib.yml"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const cv::Mat left =
      cv::imread((dir / "left_0001.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(left.type(), CV_16UC1);
  EXPECT_EQ(left.cols, 640);
  EXPECT_EQ(left.rows, 512);
  std::ifstream in(dir / "truth.json");
  const json truth = json::parse(in);
  ASSERT_EQ(truth.at("frames").size(), 2u);
  EXPECT_EQ(truth["frames"][1]["frame"], 1);
  EXPECT_EQ(truth["frames"][0]["cameras"][0]["image_width"], 640);
  // The effector moved between frames, the others did not.
  for (size_t i = 0; i < 7; ++i) {
    const json &a = truth["frames"][0]["targets"][i],
               &b = truth["frames"][1]["targets"][i];
    const bool same = a["T_world_target"] == b["T_world_target"];
    EXPECT_EQ(same, a["id"] != kEffectorTargetId) << a["id"];
  }
  cv::FileStorage calib((dir / "calib.yml").string(), cv::FileStorage::READ);
  EXPECT_EQ(int(calib["image_width"]), 640);
  fs::remove_all(dir);
}

TEST(Tool, BadOptionsExit2BadFilesExit1) {
  ASSERT_TRUE(fs::exists(tool())) << tool() << " not built";
  EXPECT_EQ(run("--frames zero"), 2);
  EXPECT_EQ(run("--bit-depth 12"), 2);
  EXPECT_EQ(run("--size 640"), 2);
  EXPECT_EQ(run("--no-such-option 1"), 2);
  EXPECT_EQ(run("--help"), 0);
  // A file or folder that cannot be used is exit 1 (tools' rule).
  EXPECT_EQ(run("--out /proc/poscom-cannot-write"), 1);
  EXPECT_EQ(run("--background /nonexistent.png"), 1);
}

} // namespace
} // namespace poscom
