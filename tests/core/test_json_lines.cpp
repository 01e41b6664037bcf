#include "poscom/core/json_lines.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace poscom;
using nlohmann::json;

TEST(JsonLines, DetectionLineHasTheContractFields) {
  ViewDetections d;
  TargetDetection t;
  t.id = 6;
  t.ratio = 0.3361;
  for (int i = 0; i < 8; ++i)
    t.vertices_px[i] = Eigen::Vector2d(100 + i, 200.125 + i);
  t.center_px = {103.5, 203.625};
  t.score = 0.97;
  d.targets.push_back(t);
  const std::string line = detections_json_line(4, 400000000, "right", d);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const json j = json::parse(line);
  EXPECT_EQ(j["frame"], 4);
  EXPECT_EQ(j["pts_ns"], 400000000);
  EXPECT_EQ(j["view"], "right");
  ASSERT_EQ(j["targets"].size(), 1u);
  EXPECT_EQ(j["targets"][0]["id"], 6);
  EXPECT_NEAR(j["targets"][0]["ratio"].get<double>(), 0.3361, 1e-9);
  ASSERT_EQ(j["targets"][0]["vertices_px"].size(), 8u);
  EXPECT_NEAR(j["targets"][0]["vertices_px"][7][1].get<double>(), 207.125,
              1e-9);
  EXPECT_NEAR(j["targets"][0]["center_px"][0].get<double>(), 103.5, 1e-9);
  EXPECT_TRUE(
      json::parse(detections_json_line(0, -1, "left", {}))["pts_ns"].is_null());
}

TEST(JsonLines, PoseLineHasRotationRowMajor) {
  FramePoses p;
  p.reference = "world";
  TargetPose t;
  t.id = 1;
  t.T_ref_target.linear() << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  t.T_ref_target.translation() << 10, 20, 1000;
  t.angle_deg = 90;
  t.rms_mm = 0.02;
  t.reprojection_px = 0.05;
  p.targets.push_back(t);
  const json j = json::parse(poses_json_line(2, 5, p));
  EXPECT_EQ(j["reference"], "world");
  const json &o = j["targets"][0];
  EXPECT_EQ(o["position_mm"], json::array({10.0, 20.0, 1000.0}));
  EXPECT_EQ(o["rotation"],
            json::array({0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0}));
  EXPECT_EQ(o["vertices_mm"].size(), 8u);
  EXPECT_EQ(o["angle_deg"], 90.0);
  EXPECT_FALSE(j.contains("world_from_left"));
}
