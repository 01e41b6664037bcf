// Fusion of several rigs' poses in one cell frame (lib/poscom/cell/
// pose_fuser.h): rendered rigs watching the default cell from different
// sides, detected and located by the library, then fused; and synthetic
// lines for the timing rules.
#include "fusion_fixture.h"
#include "poscom/cell/fused_lines.h"
#include "poscom/cell/pose_fuser.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_model.h"
#include "test_env.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>

using namespace poscom;

namespace {

constexpr int64_t kMs = 1000000;
const int64_t kT0 = 1797000000LL * 1000000000LL; // 2026-12-11, any UTC time

using test::locate_rig;
using test::rig_scene;

// Rigs turned about the cell's middle; 4 frames (noise seeds) each.
const double kRigYaws[3] = {-15, 0, 15};
const char *kRigNames[3] = {"rig-a", "rig-b", "rig-c"};
constexpr int kFrames = 4;

// Renders once for all tests: [rig][frame], true placements.
const std::vector<std::vector<FramePoses>> &rendered() {
  static const std::vector<std::vector<FramePoses>> all = [] {
    std::vector<std::vector<FramePoses>> out(3);
    for (int r = 0; r < 3; ++r)
      for (int f = 0; f < kFrames; ++f)
        out[r].push_back(
            locate_rig(rig_scene(kRigYaws[r], 100 + 10 * r + f), kRigNames[r]));
    return out;
  }();
  return all;
}

Eigen::Vector3d true_position(int id) {
  for (const RenderTarget &t : make_default_cell().targets)
    if (t.id == id)
      return t.T_world_target.translation();
  return Eigen::Vector3d::Constant(NAN);
}

PoseLine line_of(const FramePoses &poses, int64_t t_ns) {
  PoseLine l;
  l.poses = poses;
  l.stamp.capture_utc_ns = t_ns;
  return l;
}

// Feeds frame f of the given rigs (all at one capture time) and flushes.
std::vector<FusedFrame>
fuse_frames(PoseFuser &fuser,
            const std::vector<std::vector<FramePoses>> &rigs) {
  std::vector<FusedFrame> out;
  for (int f = 0; f < kFrames; ++f)
    for (const auto &rig : rigs) {
      const int64_t t = kT0 + f * 17 * kMs;
      for (FusedFrame &ff : fuser.add(line_of(rig[size_t(f)], t), t + kMs))
        out.push_back(std::move(ff));
    }
  for (FusedFrame &ff : fuser.flush())
    out.push_back(std::move(ff));
  return out;
}

double rms(const std::vector<double> &e) {
  double s = 0;
  for (double x : e)
    s += x * x;
  return e.empty() ? NAN : std::sqrt(s / double(e.size()));
}

// Position error of each target a rig located, by id, over all frames.
std::map<int, std::vector<double>>
errors_by_id(const std::vector<FramePoses> &frames) {
  std::map<int, std::vector<double>> out;
  for (const FramePoses &p : frames)
    for (const TargetPose &t : p.targets)
      out[t.id].push_back((t.position_mm() - true_position(t.id)).norm());
  return out;
}

TEST(PoseFusion, RenderedRigsSeeTheCell) {
  for (int r = 0; r < 3; ++r) {
    int located = 0;
    for (const FramePoses &p : rendered()[size_t(r)])
      located += int(p.targets.size());
    std::printf("%s (yaw %+.0f deg): %d of %d poses\n", kRigNames[r],
                kRigYaws[r], located, 7 * kFrames);
    EXPECT_GE(located, 6 * kFrames) << kRigNames[r];
  }
}

// The fused pose is at least as good as the better rig's, target by target
// over the frames, when the weights are the lines' own covariances (the
// rendered rigs' calibrations are exact, so the placement floor is off).
TEST(PoseFusion, FusedErrorNoWorseThanTheBetterRig) {
  FuserOptions o;
  o.fusion.rig_sigma_mm = 0;
  o.fusion.rig_sigma_deg = 0;
  PoseFuser fuser(o);
  const auto &r = rendered();
  const auto fused = fuse_frames(fuser, {r[0], r[2]});
  ASSERT_EQ(fused.size(), size_t(kFrames));
  const auto ea = errors_by_id(r[0]), ec = errors_by_id(r[2]);
  std::vector<double> all_a, all_c, all_f;
  for (const FusedFrame &f : fused)
    for (const FusedTarget &t : f.targets) {
      if (t.rigs.size() < 2)
        continue;
      EXPECT_TRUE(t.consistent) << "target " << t.pose.id;
      all_f.push_back((t.pose.position_mm() - true_position(t.pose.id)).norm());
    }
  for (const auto &[id, e] : ea)
    if (ec.count(id)) {
      all_a.insert(all_a.end(), e.begin(), e.end());
      all_c.insert(all_c.end(), ec.at(id).begin(), ec.at(id).end());
    }
  std::printf("position RMS: rig-a %.4f mm, rig-c %.4f mm, fused %.4f mm "
              "(%zu fused poses)\n",
              rms(all_a), rms(all_c), rms(all_f), all_f.size());
  ASSERT_GE(all_f.size(), size_t(5 * kFrames));
  EXPECT_LE(rms(all_f), std::min(rms(all_a), rms(all_c)));
  EXPECT_LT(rms(all_f), 0.1);
  EXPECT_EQ(fuser.stats().disagreements, 0);
}

// One rig's placement 2 mm off: among three rigs it is named and left out,
// the fused pose stays right; between two, both are flagged and the poses
// marked inconsistent (nothing tells which rig moved).
TEST(PoseFusion, ShiftedRigIsFlagged) {
  const auto &r = rendered();
  std::vector<FramePoses> shifted;
  for (int f = 0; f < kFrames; ++f)
    shifted.push_back(
        locate_rig(rig_scene(kRigYaws[2], 120 + f), kRigNames[2], {2.0, 0, 0}));
  {
    PoseFuser fuser;
    const auto fused = fuse_frames(fuser, {r[0], r[1], shifted});
    int left_out = 0, shared = 0;
    std::vector<double> err;
    for (const FusedFrame &f : fused)
      for (const FusedTarget &t : f.targets) {
        if (t.rigs.size() + t.left_out.size() < 3)
          continue;
        ++shared;
        left_out += t.left_out == std::vector<std::string>{"rig-c"};
        err.push_back((t.pose.position_mm() - true_position(t.pose.id)).norm());
      }
    std::printf("three rigs, rig-c 2 mm off: left out of %d of %d fused "
                "targets, fused RMS %.4f mm\n",
                left_out, shared, rms(err));
    EXPECT_GE(shared, 5 * kFrames);
    EXPECT_EQ(left_out, shared);
    EXPECT_LT(rms(err), 0.1);
    EXPECT_TRUE(fuser.rigs().at("rig-c").flagged);
    EXPECT_NEAR(fuser.rigs().at("rig-c").offset_mm, 2.0, 0.15);
    EXPECT_FALSE(fuser.rigs().at("rig-a").flagged);
    EXPECT_FALSE(fuser.rigs().at("rig-b").flagged);
    std::vector<RigState> flagged;
    int heard = 0;
    for (const RigChange &c : fuser.take_rig_changes()) {
      heard += c.what == RigChange::What::kHeard;
      if (c.what == RigChange::What::kFlagged)
        flagged.push_back(c.state);
    }
    EXPECT_EQ(heard, 3);
    ASSERT_EQ(flagged.size(), 1u);
    EXPECT_EQ(flagged[0].rig, "rig-c");
    const auto j = nlohmann::json::parse(rig_state_json(flagged[0]));
    EXPECT_EQ(j["state"], "disagrees");
  }
  {
    PoseFuser fuser;
    const auto fused = fuse_frames(fuser, {r[0], shifted});
    int inconsistent = 0, shared = 0;
    for (const FusedFrame &f : fused)
      for (const FusedTarget &t : f.targets)
        if (t.rigs.size() == 2) {
          ++shared;
          inconsistent += !t.consistent;
          for (const RigOffset &o : t.offsets)
            EXPECT_NEAR(o.position_mm, 2.0, 0.15) << o.rig;
        }
    EXPECT_GE(shared, 5 * kFrames);
    EXPECT_EQ(inconsistent, shared);
    EXPECT_TRUE(fuser.rigs().at("rig-a").flagged);
    EXPECT_TRUE(fuser.rigs().at("rig-c").flagged);
  }
}

// --- Synthetic lines: the timing and labelling rules -----------------------

TargetPose pose_at(const Eigen::Vector3d &p, double yaw_deg = 0) {
  TargetPose t;
  t.id = 4;
  t.T_ref_target.translation() = p;
  t.T_ref_target.linear() =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  t.symmetry = "x-toward-reference-+x";
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
  C.diagonal() << 1e-3, 1e-3, 1e-3, 1e-7, 1e-7, 1e-7;
  t.covariance = C;
  return t;
}

PoseLine synthetic(const char *rig, int64_t t_ns, const TargetPose &p,
                   const std::string &reference = "world") {
  PoseLine l;
  l.poses.rig = rig;
  l.poses.reference = reference;
  l.poses.targets = {p};
  l.stamp.capture_utc_ns = t_ns;
  return l;
}

// Lets the fuser hear rigs `names` once, before kT0, and its start-up wait
// pass: from then on an instant goes out as soon as they all reported.
void prime(PoseFuser &fuser, const std::vector<const char *> &names) {
  const int64_t t = kT0 - 1000 * kMs;
  for (const char *n : names)
    fuser.add(synthetic(n, t, pose_at({0, 0, 1000})), t);
  fuser.poll(t + 60 * kMs);
  for (const char *n : names)
    fuser.add(synthetic(n, t + 100 * kMs, pose_at({0, 0, 1000})),
              t + 100 * kMs);
}

TEST(PoseFusion, FirstInstantsWaitForRigsNotYetHeard) {
  PoseFuser fuser;
  const TargetPose p = pose_at({0, 0, 1000});
  EXPECT_TRUE(fuser.add(synthetic("a", kT0, p), kT0 + kMs).empty());
  EXPECT_TRUE(
      fuser.add(synthetic("b", kT0 + 2 * kMs, p), kT0 + 3 * kMs).empty());
  const auto out = fuser.poll(kT0 + 51 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].rigs.size(), 2u);
}

TEST(PoseFusion, HalfTurnLabellingIsMadeOne) {
  PoseFuser fuser;
  prime(fuser, {"a", "b"});
  TargetPose turned = pose_at({10, 20, 1000}, 30);
  turned.T_ref_target.linear() =
      turned.rotation() * Eigen::Vector3d(-1, -1, 1).asDiagonal();
  fuser.add(synthetic("a", kT0, pose_at({10, 20, 1000}, 30)), kT0);
  const auto out = fuser.add(synthetic("b", kT0, turned), kT0);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].targets.size(), 1u);
  const FusedTarget &t = out[0].targets[0];
  EXPECT_EQ(t.rigs.size(), 2u);
  EXPECT_TRUE(t.consistent);
  EXPECT_LT(Eigen::AngleAxisd(t.pose.rotation().transpose() *
                              pose_at({0, 0, 0}, 30).rotation())
                .angle(),
            1e-9);
}

TEST(PoseFusion, InstantsWaitForEveryRigThenTimeOut) {
  PoseFuser fuser;
  prime(fuser, {"a", "b"});
  const TargetPose p = pose_at({0, 0, 1000});
  // Both rigs known; rig b's camera runs 5 ms after rig a's.
  EXPECT_TRUE(fuser.add(synthetic("a", kT0, p), kT0 + kMs).empty());
  auto out = fuser.add(synthetic("b", kT0 + 5 * kMs, p), kT0 + 6 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].rigs.size(), 2u);
  EXPECT_FALSE(out[0].timed_out);
  EXPECT_EQ(out[0].capture_utc_ns, kT0 + 2500000);
  // Next instant: only a reports; it waits max_wait_ms for b.
  const int64_t t1 = kT0 + 17 * kMs;
  EXPECT_TRUE(fuser.add(synthetic("a", t1, p), t1 + kMs).empty());
  EXPECT_TRUE(fuser.poll(t1 + 40 * kMs).empty());
  out = fuser.poll(t1 + 52 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].timed_out);
  EXPECT_EQ(out[0].rigs, std::vector<std::string>{"a"});
  // b's line for that instant comes too late: counted, not fused.
  EXPECT_TRUE(
      fuser.add(synthetic("b", t1 + 5 * kMs, p), t1 + 60 * kMs).empty());
  EXPECT_EQ(fuser.stats().late, 1);
  // Lines that cannot be fused are counted.
  fuser.add(synthetic("", t1 + 34 * kMs, p), t1 + 61 * kMs);
  fuser.add(synthetic("c", t1 + 34 * kMs, p, "left-camera"), t1 + 62 * kMs);
  EXPECT_EQ(fuser.stats().unnamed, 1);
  EXPECT_EQ(fuser.stats().other_reference, 1);
  // Once b is silent for rig_timeout_ms, a's instants go out at once.
  const int64_t t2 = t1 + 2000 * kMs;
  out = fuser.add(synthetic("a", t2, p), t2);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0].timed_out);
}

// A target moving at 0.5 m/s, seen by two rigs whose cameras are 6 ms apart:
// 3 mm apart as captured; carried to the instant's time they agree.
TEST(PoseFusion, MovingTargetIsCarriedToTheInstant) {
  PoseFuser fuser;
  prime(fuser, {"a", "b"});
  const Eigen::Vector3d v_mm_per_ms(0.5, 0, 0);
  std::vector<FusedFrame> out;
  for (int f = 0; f < 6; ++f) {
    const int64_t ta = kT0 + f * 17 * kMs, tb = ta + 6 * kMs;
    const auto at = [&](int64_t t) {
      return pose_at(Eigen::Vector3d(0, 0, 1000) +
                     v_mm_per_ms * double(t - kT0) / kMs);
    };
    for (auto &ff : fuser.add(synthetic("a", ta, at(ta)), ta + kMs))
      out.push_back(ff);
    for (auto &ff : fuser.add(synthetic("b", tb, at(tb)), tb + kMs))
      out.push_back(ff);
  }
  ASSERT_EQ(out.size(), 6u);
  // From the second instant on both rigs have a velocity.
  for (size_t f = 1; f < out.size(); ++f) {
    const FusedTarget &t = out[f].targets.at(0);
    const Eigen::Vector3d truth =
        Eigen::Vector3d(0, 0, 1000) +
        v_mm_per_ms * double(out[f].capture_utc_ns - kT0) / kMs;
    EXPECT_LT((t.pose.position_mm() - truth).norm(), 1e-6) << f;
    for (const RigOffset &o : t.offsets)
      EXPECT_LT(o.position_mm, 1e-6) << o.rig;
  }
  EXPECT_NEAR(out[0].targets[0].offsets[0].position_mm, 3.0, 1e-6);
}

TEST(PoseFusion, FusedLineIsAPoseLine) {
  PoseFuser fuser;
  prime(fuser, {"a", "b"});
  fuser.add(synthetic("a", kT0, pose_at({1, 2, 1000})), kT0);
  const auto out = fuser.add(synthetic("b", kT0, pose_at({1.2, 2, 1000})), kT0);
  ASSERT_EQ(out.size(), 1u);
  const std::string line = fused_json_line(out[0], "fused");
  const PoseLine back = parse_pose_line(line, "fused line");
  EXPECT_EQ(back.poses.rig, "fused");
  EXPECT_EQ(back.poses.reference, "world");
  ASSERT_EQ(back.poses.targets.size(), 1u);
  EXPECT_NEAR(back.poses.targets[0].position_mm().x(), 1.1, 1e-4);
  ASSERT_TRUE(back.poses.targets[0].covariance);
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["targets"][0]["rigs"], nlohmann::json({"a", "b"}));
  EXPECT_EQ(j["targets"][0]["consistent"], true);
  EXPECT_NEAR(j["targets"][0]["offsets"][0]["offset_mm"].get<double>(), 0.2,
              1e-4);
}

// A rig whose clock is 5 s off (or lines a broker held back) must not open
// an instant that holds back all others.
TEST(PoseFusion, LinesFarFromTheClockAreCountedNotFused) {
  PoseFuser fuser;
  prime(fuser, {"a", "b"});
  const TargetPose p = pose_at({0, 0, 1000});
  EXPECT_TRUE(
      fuser.add(synthetic("b", kT0 + 5000 * kMs, p), kT0 + kMs).empty());
  EXPECT_TRUE(
      fuser.add(synthetic("a", kT0 - 3000 * kMs, p), kT0 + kMs).empty());
  EXPECT_EQ(fuser.stats().clock_offset, 2);
  fuser.add(synthetic("a", kT0, p), kT0 + kMs);
  const auto out = fuser.add(synthetic("b", kT0 + 2 * kMs, p), kT0 + 3 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].rigs.size(), 2u);
  EXPECT_EQ(fuser.stats().late, 0);
}

// A rig knocked 80 mm out of place still sees the same single target: it
// must be named as disagreeing, not add a second target of that id.
TEST(PoseFusion, RigMovedFarIsLeftOutNotASecondTarget) {
  PoseFuser fuser;
  prime(fuser, {"a", "b", "c"});
  for (int f = 0; f < 4; ++f) {
    const int64_t t = kT0 + f * 17 * kMs;
    fuser.add(synthetic("a", t, pose_at({0, 0, 1000})), t + kMs);
    fuser.add(synthetic("b", t, pose_at({0.1, 0, 1000})), t + kMs);
    const auto out =
        fuser.add(synthetic("c", t, pose_at({80, 0, 1000})), t + kMs);
    ASSERT_EQ(out.size(), 1u);
    ASSERT_EQ(out[0].targets.size(), 1u);
    const FusedTarget &ft = out[0].targets[0];
    EXPECT_EQ(ft.left_out, std::vector<std::string>{"c"});
    EXPECT_NEAR(ft.pose.position_mm().x(), 0.05, 1e-3);
  }
  EXPECT_TRUE(fuser.rigs().at("c").flagged);
  EXPECT_NEAR(fuser.rigs().at("c").offset_mm, 79.95, 0.01);
}

// Two targets of one id in view (a rig's lines labelling the second one
// either way from frame to frame): each keeps its own labelling.
TEST(PoseFusion, TwoInstancesOfAnIdKeepTheirOwnLabelling) {
  PoseFuser fuser;
  prime(fuser, {"a"});
  std::map<int, Eigen::Matrix3d> first;
  for (int f = 0; f < 6; ++f) {
    const int64_t t = kT0 + f * 17 * kMs;
    PoseLine l = synthetic("a", t, pose_at({0, 0, 1000}, 10));
    l.poses.targets.push_back(pose_at({200, 0, 1000}, f % 2 ? 100 + 180 : 100));
    auto out = fuser.add(l, t + kMs);
    if (out.empty())
      out = fuser.poll(t + 60 * kMs);
    ASSERT_EQ(out.size(), 1u) << f;
    ASSERT_EQ(out[0].targets.size(), 2u);
    for (const FusedTarget &ft : out[0].targets) {
      const int which = ft.pose.position_mm().x() > 100;
      if (!first.count(which))
        first[which] = ft.pose.rotation();
      EXPECT_LT(Eigen::AngleAxisd(ft.pose.rotation() * first[which].transpose())
                    .angle(),
                1e-9)
          << "frame " << f << ", instance " << which;
    }
  }
}

} // namespace
