// ROBOT.csv in its four rotation formats, pose JSON lines, and pairing them
// into stations by frame, by order and by time.
#include "poscom/cell/rotation.h"
#include "poscom/cell/station_files.h"
#include "poscom/core/error.h"

#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>
#include <vector>

using namespace poscom;

namespace {

// Files written by a test, removed when the program ends.
struct TempFiles {
  std::vector<std::string> paths;
  ~TempFiles() {
    for (const auto &p : paths)
      std::remove(p.c_str());
  }
} temp_files;

std::string temp_file(const std::string &name, const std::string &text) {
  const std::string path =
      "/tmp/poscom_cell_" + std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  temp_files.paths.push_back(path);
  return path;
}

Eigen::Matrix3d some_rotation() {
  return rotation_exp(Eigen::Vector3d(0.3, -0.7, 1.9));
}

} // namespace

TEST(Rotation, FormatsRoundTrip) {
  const Eigen::Matrix3d R = some_rotation();
  for (const char *f : {"quat", "rotvec", "kuka", "fanuc"}) {
    const RotationFormat fmt = parse_rotation_format(f);
    const Eigen::Matrix3d back =
        rotation_from_values(fmt, rotation_to_values(fmt, R));
    EXPECT_LT((back - R).norm(), 1e-12) << f;
  }
  EXPECT_THROW(parse_rotation_format("euler"), Error);
}

TEST(Rotation, ControllerConventions) {
  // KUKA A about z first: A = 90 deg maps x to y.
  const Eigen::Matrix3d K =
      rotation_from_values(RotationFormat::Kuka, {90, 0, 0});
  EXPECT_LT((K * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
            1e-12);
  // FANUC W about x (applied first), R about z (last): W,P,R = 0,0,90 is
  // the same as KUKA A = 90; W = 90 alone turns y into z.
  EXPECT_LT(
      (rotation_from_values(RotationFormat::Fanuc, {0, 0, 90}) - K).norm(),
      1e-12);
  const Eigen::Matrix3d W =
      rotation_from_values(RotationFormat::Fanuc, {90, 0, 0});
  EXPECT_LT((W * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(),
            1e-12);
  // A = 30, B = 20, C = 10 is Rz(30) Ry(20) Rx(10).
  const Eigen::Matrix3d Z =
      (Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  EXPECT_LT(
      (rotation_from_values(RotationFormat::Kuka, {30, 20, 10}) - Z).norm(),
      1e-12);
  EXPECT_THROW(rotation_from_values(RotationFormat::Quaternion, {1, 1, 0, 0}),
               Error);
}

TEST(StationFiles, RobotCsvFormats) {
  const Eigen::Matrix3d R = some_rotation();
  const auto q = rotation_to_values(RotationFormat::Quaternion, R);
  const auto k = rotation_to_values(RotationFormat::Kuka, R);
  char row[256];
  std::snprintf(row, sizeof row, "3,100.5,-20,300,%.15g,%.15g,%.15g,%.15g\n",
                q[0], q[1], q[2], q[3]);
  const auto rows = load_robot_csv(
      temp_file("q.csv",
                std::string("frame,x_mm,y_mm,z_mm,qw,qx,qy,qz\n") + row),
      RotationFormat::Quaternion);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].frame, 3);
  EXPECT_DOUBLE_EQ(rows[0].T_base_flange.translation().x(), 100.5);
  EXPECT_LT((rows[0].T_base_flange.linear() - R).norm(), 1e-12);
  // Columns in another order, KUKA angles, time instead of frame.
  std::snprintf(row, sizeof row, "%.15g,%.15g,%.15g,1,2,3,0.25\n", k[2], k[1],
                k[0]);
  const auto kr = load_robot_csv(
      temp_file("k.csv",
                std::string("c_deg,b_deg,a_deg,x_mm,y_mm,z_mm,time_s\n") + row),
      RotationFormat::Kuka);
  ASSERT_EQ(kr.size(), 1u);
  EXPECT_DOUBLE_EQ(kr[0].time_s, 0.25);
  EXPECT_LT((kr[0].T_base_flange.linear() - R).norm(), 1e-12);
}

TEST(StationFiles, RobotCsvErrorsNameTheProblem) {
  auto message = [](const std::string &text, RotationFormat f) {
    try {
      load_robot_csv(temp_file("bad.csv", text), f);
    } catch (const Error &e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("frame,x_mm,y_mm,z_mm,qw,qx,qy,qz\n1,2,3,4,1,0,0,0\n",
                    RotationFormat::RotationVector)
                .find("no column 'rx'"),
            std::string::npos);
  EXPECT_NE(message("frame,x_mm,y_mm,z_mm,rx,ry,rz\n1,2,abc,4,0,0,0\n",
                    RotationFormat::RotationVector)
                .find(":2: y_mm: 'abc' is not a number"),
            std::string::npos);
  EXPECT_NE(
      message("frame,x_mm,y_mm,z_mm,rx,ry,rz\n", RotationFormat::RotationVector)
          .find("no rows"),
      std::string::npos);
}

TEST(StationFiles, PoseLinesAndPairing) {
  const std::string line0 =
      R"({"schema_version":1,"frame":7,"pts_ns":1000000000,"reference":"left-camera","targets":[{"id":2,"position_mm":[1,2,1000],"rotation":[1,0,0,0,-1,0,0,0,-1]},{"id":5,"position_mm":[0,0,900],"rotation":[1,0,0,0,1,0,0,0,1]}]})";
  const std::string line1 =
      R"({"schema_version":1,"frame":8,"pts_ns":null,"capture_utc":"2026-12-16T15:04:05.500Z","reference":"left-camera","targets":[{"id":2,"position_mm":[3,4,1000],"rotation":[1,0,0,0,1,0,0,0,1]}]})";
  const std::string line2 =
      R"({"frame":9,"targets":[{"id":5,"position_mm":[0,0,900],"rotation":[1,0,0,0,1,0,0,0,1]}]})";
  const std::string path =
      temp_file("p.jsonl", line0 + "\n" + line1 + "\n" + line2 + "\n");
  int skipped = 0;
  const auto obs = load_target_poses(path, 2, &skipped);
  ASSERT_EQ(obs.size(), 2u);
  EXPECT_EQ(skipped, 1);
  EXPECT_EQ(obs[0].frame, 7);
  EXPECT_EQ(obs[0].pts_ns, 1000000000);
  EXPECT_DOUBLE_EQ(obs[0].T_rig_target.translation().z(), 1000);
  EXPECT_NEAR(obs[1].capture_s, 1797433445.5, 1e-3);
  // Two targets and no --target-id: ambiguous.
  EXPECT_THROW(load_target_poses(path, -1), Error);

  std::vector<RobotRow> robot(2);
  robot[0].frame = 8;
  robot[1].frame = 7;
  robot[0].T_base_flange.translation().x() = 80;
  const auto by_frame = pair_stations(robot, obs, 0.05);
  ASSERT_EQ(by_frame.size(), 2u);
  EXPECT_DOUBLE_EQ(by_frame[0].T_rig_target.translation().x(), 3);
  EXPECT_EQ(by_frame[0].label, "frame 8");
  // Frames that do not pair: in order, as the counts agree.
  robot[0].frame = 0;
  robot[1].frame = 0;
  const auto in_order = pair_stations(robot, obs, 0.05);
  EXPECT_DOUBLE_EQ(in_order[0].T_rig_target.translation().x(), 1);
  // By time: pts_ns first, else capture_utc.
  robot[0].time_s = 1797433445.52;
  robot[1].time_s = 1.01;
  const auto by_time = pair_stations(robot, obs, 0.05);
  EXPECT_DOUBLE_EQ(by_time[0].T_rig_target.translation().x(), 3);
  EXPECT_DOUBLE_EQ(by_time[1].T_rig_target.translation().x(), 1);
  robot[1].time_s = 1.2;
  EXPECT_THROW(pair_stations(robot, obs, 0.05), Error);
  robot.pop_back();
  robot[0].time_s = NAN;
  EXPECT_THROW(pair_stations(robot, obs, 0.05), Error); // 1 row, 2 lines
}

TEST(StationFiles, BadPoseLines) {
  EXPECT_THROW(load_target_poses(temp_file("b1.jsonl", "{not json\n"), -1),
               Error);
  EXPECT_THROW(
      load_target_poses(
          temp_file(
              "b2.jsonl",
              R"({"targets":[{"id":1,"position_mm":[1,2],"rotation":[1,0,0,0,1,0,0,0,1]}]})"
              "\n"),
          -1),
      Error);
  EXPECT_THROW(
      load_target_poses(
          temp_file(
              "b3.jsonl",
              R"({"targets":[{"id":1,"position_mm":[1,2,3],"rotation":[2,0,0,0,1,0,0,0,1]}]})"
              "\n"),
          -1),
      Error);
  EXPECT_THROW(load_target_poses("/nonexistent/poses.jsonl", -1), Error);
}
