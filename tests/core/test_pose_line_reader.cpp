// Pose lines read back (poscom-fuse, hand-eye station files): what the writer
// puts in comes out to the line's decimals, and a line that is wrong is
// refused with its place and field named.
#include "poscom/core/error.h"
#include "poscom/core/json_lines.h"
#include "poscom/core/pose_line_reader.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

using namespace poscom;
using nlohmann::json;

namespace {

TargetPose sample_pose(int id) {
  TargetPose t;
  t.id = id;
  t.T_ref_target.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())
          .toRotationMatrix();
  t.T_ref_target.translation() = Eigen::Vector3d(130.25, -40.5, 998.75);
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
    t.vertices_mm[i] = Eigen::Vector3d(100 + i, -20 - i, 990 + 2 * i);
  t.angle_deg = 5.3195;
  t.rms_mm = 0.0911;
  t.reprojection_px = 0.0202;
  t.symmetry = "continued:x-toward-reference-+x";
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Identity();
  A(0, 3) = 0.4;
  A(2, 5) = -0.3;
  t.covariance = 1e-4 * A * A.transpose();
  return t;
}

std::string sample_line() {
  LineStamp s;
  s.frame = 17;
  s.pts_ns = 283333333;
  s.capture_utc_ns = 1797433445123000000; // 2026-12-16T15:04:05.123Z
  FramePoses p;
  p.reference = "world";
  p.rig = "cell3-north";
  p.targets = {sample_pose(4), sample_pose(10)};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-0.0011, 0.1066, -0.5213);
  p.T_world_left = T;
  return poses_json_line(s, p);
}

// The line with one field replaced; the refusal must name `field`.
void expect_refused(const std::string &line, const std::string &field) {
  try {
    parse_pose_line(line, "rig-a.jsonl:3");
    FAIL() << "accepted: " << line;
  } catch (const Error &e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rig-a.jsonl:3"), std::string::npos) << what;
    EXPECT_NE(what.find(field), std::string::npos) << what;
  }
}

std::string with(const std::string &pointer, const json &value) {
  json j = json::parse(sample_line());
  j[json::json_pointer(pointer)] = value;
  return j.dump();
}

} // namespace

TEST(PoseLineReader, ReadsBackWhatTheWriterWrote) {
  const PoseLine l = parse_pose_line(sample_line(), "here");
  EXPECT_EQ(l.stamp.frame, 17);
  EXPECT_EQ(l.stamp.pts_ns, 283333333);
  EXPECT_EQ(l.stamp.capture_utc_ns, 1797433445123000000);
  EXPECT_EQ(l.poses.reference, "world");
  EXPECT_EQ(l.poses.rig, "cell3-north");
  ASSERT_EQ(l.poses.targets.size(), 2u);
  const TargetPose want = sample_pose(10), &got = l.poses.targets[1];
  EXPECT_EQ(got.id, 10);
  EXPECT_LT((got.position_mm() - want.position_mm()).norm(), 1e-4);
  // Rotation entries are written to 6 decimals.
  EXPECT_LT((got.rotation() - want.rotation()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR((got.rotation().transpose() * got.rotation() -
               Eigen::Matrix3d::Identity())
                  .norm(),
              0.0, 1e-12);
  EXPECT_LT((got.vertices_mm[7] - want.vertices_mm[7]).norm(), 1e-4);
  EXPECT_NEAR(got.angle_deg, 5.3195, 1e-4);
  EXPECT_NEAR(got.rms_mm, 0.0911, 1e-4);
  EXPECT_EQ(got.symmetry, want.symmetry);
  ASSERT_TRUE(got.covariance.has_value());
  // 4 significant digits.
  EXPECT_LT(((*got.covariance - *want.covariance).array() /
             (want.covariance->array().abs() + 1e-12))
                .abs()
                .maxCoeff(),
            1e-3);
  ASSERT_TRUE(l.poses.T_world_left.has_value());
  EXPECT_NEAR(l.poses.T_world_left->translation().z(), -0.5213, 1e-9);
}

TEST(PoseLineReader, NullsAndUnknownFields) {
  json j = json::parse(sample_line());
  j["capture_utc"] = nullptr;
  j["pts_ns"] = nullptr;
  j["rig"] = nullptr;
  j["a_field_of_a_later_schema"] = {1, 2};
  j["targets"][0].erase("covariance");
  const PoseLine l = parse_pose_line(j.dump(), "here");
  EXPECT_EQ(l.stamp.capture_utc_ns, -1);
  EXPECT_EQ(l.stamp.pts_ns, -1);
  EXPECT_EQ(l.poses.rig, "");
  EXPECT_FALSE(l.poses.targets[0].covariance.has_value());
  EXPECT_TRUE(l.poses.targets[1].covariance.has_value());
}

TEST(PoseLineReader, RefusesWhatIsWrongAndNamesIt) {
  expect_refused("{\"frame\": 1,", "not JSON");
  expect_refused("[1, 2]", "not a JSON object");
  expect_refused(with("/view", "left"), "detection line");
  expect_refused(with("/targets", 3), "targets");
  expect_refused(with("/reference", nullptr), "reference");
  expect_refused(with("/capture_utc", "yesterday"), "capture_utc");
  expect_refused(with("/capture_utc", "2026-13-01T00:00:00.000Z"),
                 "capture_utc");
  expect_refused(with("/rig", "cell 3/north"), "rig");
  expect_refused(with("/frame", 1.5), "frame");
  expect_refused(with("/targets/1/id", "ten"), "targets[1].id");
  expect_refused(with("/targets/0/position_mm/2", 1e300), "position_mm");
  expect_refused(with("/targets/0/position_mm", json::array({1, 2})),
                 "position_mm");
  expect_refused(with("/targets/0/rotation/0", 2.0), "not a rotation");
  // A reflection is orthonormal but not a rotation.
  expect_refused(
      with("/targets/0/rotation", json::array({-1, 0, 0, 0, 1, 0, 0, 0, 1})),
      "not a rotation");
  expect_refused(with("/targets/0/vertices_mm", json::array({})),
                 "vertices_mm");
  expect_refused(with("/targets/0/covariance/0", -1e-4), "negative variance");
  // Diagonal positive, but x and y correlated beyond 1: never a covariance.
  json bad = json::array();
  for (int k = 0; k < 36; ++k)
    bad.push_back(k % 7 == 0 ? 1.0 : 0.0);
  bad[1] = bad[6] = 3.0;
  expect_refused(with("/targets/1/covariance", bad), "positive semi-definite");
  expect_refused(with("/world_from_left/rotation/4", 0.5), "world_from_left");
}

TEST(PoseLineReader, UtcTimes) {
  EXPECT_EQ(parse_utc_iso8601_ns("1970-01-01T00:00:00Z"), 0);
  EXPECT_EQ(parse_utc_iso8601_ns("1970-01-01T00:00:01.5Z"), 1500000000);
  EXPECT_EQ(parse_utc_iso8601_ns("2026-12-16T15:04:05.123Z"),
            1797433445123000000);
  EXPECT_EQ(parse_utc_iso8601_ns("2026-12-16T15:04:05.123456789Z"),
            1797433445123456789);
  // What the writer produces reads back to the millisecond.
  EXPECT_EQ(parse_utc_iso8601_ns(utc_iso8601_ms(1797433445123987654)),
            1797433445123000000);
  for (const char *bad :
       {"", "2026-12-16", "2026-12-16T15:04:05", "2026-12-16T15:04:05.1+01:00",
        "2026-12-16T24:00:00Z", "2026-00-16T15:04:05Z", "1969-12-31T23:59:59Z",
        "2026-12-16T15:04:05.123Zjunk"})
    EXPECT_EQ(parse_utc_iso8601_ns(bad), -1) << bad;
}
