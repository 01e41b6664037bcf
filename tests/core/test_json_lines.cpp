#include "poscom/core/json_lines.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <vector>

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

// The header every line starts with, in this order: schema_version, frame,
// pts_ns, capture_utc, source.
std::vector<std::string> first_keys(const std::string &line, size_t n) {
  const auto j = nlohmann::ordered_json::parse(line);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end() && keys.size() < n; ++it)
    keys.push_back(it.key());
  return keys;
}

const std::vector<std::string> kHeader = {"schema_version", "frame", "pts_ns",
                                          "capture_utc", "source"};

TEST(JsonLines, HeaderFirstWithSchemaVersionCaptureTimeAndSource) {
  LineStamp s;
  s.frame = 7;
  s.pts_ns = 700000000;
  // 2026-12-16T15:04:05.123456789Z
  s.capture_utc_ns = 1797433445123456789LL;
  s.source = {"left_0007.png"};
  const std::string d = detections_json_line(s, "left", {});
  EXPECT_EQ(first_keys(d, 5), kHeader);
  const json jd = json::parse(d);
  EXPECT_EQ(jd["schema_version"], 1);
  EXPECT_EQ(jd["frame"], 7);
  EXPECT_EQ(jd["pts_ns"], 700000000);
  EXPECT_EQ(jd["capture_utc"], "2026-12-16T15:04:05.123Z"); // truncated
  EXPECT_EQ(jd["source"], "left_0007.png");
  EXPECT_EQ(jd["view"], "left");

  s.source = {"l.png", "r.png"};
  FramePoses p;
  p.reference = "left-camera";
  const std::string pl = poses_json_line(s, p);
  EXPECT_EQ(first_keys(pl, 5), kHeader);
  const json jp = json::parse(pl);
  EXPECT_EQ(jp["schema_version"], 1);
  EXPECT_EQ(jp["source"], json({{"left", "l.png"}, {"right", "r.png"}}));
  EXPECT_EQ(jp["reference"], "left-camera");
  EXPECT_TRUE(jp["rig"].is_null());
  p.rig = "cell-3";
  EXPECT_EQ(json::parse(poses_json_line(s, p))["rig"], "cell-3");
  p.rig.clear();

  // Unknown: null, never left out.
  const json jn = json::parse(poses_json_line(3, -1, p));
  EXPECT_EQ(first_keys(poses_json_line(3, -1, p), 5), kHeader);
  EXPECT_TRUE(jn["pts_ns"].is_null());
  EXPECT_TRUE(jn["capture_utc"].is_null());
  EXPECT_TRUE(jn["source"].is_null());
}

// A rig name is one MQTT topic level and a file-name part.
TEST(JsonLines, RigNames) {
  for (const char *ok : {"rig1", "cell-3", "north_rig.A", "R"})
    EXPECT_EQ(rig_name_problem(ok), "") << ok;
  for (const std::string &bad :
       {std::string(""), std::string("cell/3"), std::string("cell 3"),
        std::string("a+b"), std::string("#"), std::string(65, 'r')})
    EXPECT_NE(rig_name_problem(bad), "") << bad;
  EXPECT_EQ(rig_name_problem(std::string(64, 'r')), "");
}

TEST(JsonLines, UtcIso8601WithMilliseconds) {
  EXPECT_EQ(utc_iso8601_ms(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(utc_iso8601_ms(999999), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(utc_iso8601_ms(1000000), "1970-01-01T00:00:00.001Z");
  // A leap day and the last millisecond of a year.
  EXPECT_EQ(utc_iso8601_ms(951782400000000000LL), "2000-02-29T00:00:00.000Z");
  EXPECT_EQ(utc_iso8601_ms(1798761599999000000LL), "2026-12-31T23:59:59.999Z");
}

// "mark" only on marked targets: lines of plain targets keep their layout.
TEST(JsonLines, DetectionLineCarriesTheMarkOfMarkedTargets) {
  ViewDetections d;
  d.targets.resize(3);
  d.targets[1].mark = MarkState::kFound;
  d.targets[2].mark = MarkState::kHidden;
  const json j = json::parse(detections_json_line(0, 0, "left", d));
  EXPECT_FALSE(j["targets"][0].contains("mark"));
  EXPECT_EQ(j["targets"][1]["mark"], "found");
  EXPECT_EQ(j["targets"][2]["mark"], "hidden");
}
