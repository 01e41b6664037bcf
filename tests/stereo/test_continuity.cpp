// One target, one labelling over time: a target turning 360 deg about its
// normal over 120 rendered frames, tilting as it goes, through the detector
// and the Locator. With the fixed rule ("x-toward-reference-+x") the
// published rotation jumps by 180 deg twice a turn; with PoseContinuity it
// follows the truth frame by frame.
#include "poscom/core/facing_pose.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_model.h"
#include "poscom/stereo/pose_continuity.h"
#include "true_model.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <optional>

using namespace poscom;

namespace {

constexpr int kFrames = 120;
constexpr int kId = 8;

double deg(double d) { return d * M_PI / 180; }

double angle_deg(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

// Frame k: turned 3k deg in its plane, tilted up to 20 deg about an axis
// that itself turns, 800 mm in front of the left camera (world frame).
Eigen::Isometry3d true_pose(int k) {
  const double s = 2 * M_PI * k / kFrames;
  Eigen::Isometry3d T =
      facing_pose(Eigen::Vector3d(120 + 20 * std::sin(s), -10, 800), 3.0 * k);
  const Eigen::Vector3d axis(std::cos(s / 2), std::sin(s / 2), 0);
  T.linear() =
      Eigen::AngleAxisd(deg(20 * std::sin(s)), axis).toRotationMatrix() *
      T.linear();
  return T;
}

struct Sequence {
  Scene scene = make_default_cell();
  std::shared_ptr<const StereoModel> model;
  std::vector<std::optional<FramePoses>> frames;

  Sequence() {
    scene.conditions.read_noise_dn = 1.0;
    model = test::true_model(scene);
    RenderTarget t = scene.targets.front();
    for (const auto &c : scene.targets)
      if (c.id == kId)
        t = c;
    const Locator loc(model, Catalog::thesis_default());
    for (int k = 0; k < kFrames; ++k) {
      t.T_world_target = true_pose(k);
      scene.targets = {t};
      scene.conditions.seed = uint64_t(k + 1);
      ViewDetections det[2];
      for (int v = 0; v < 2; ++v) {
        DetectorOptions o;
        o.camera = scene.cameras[v].intrinsics;
        det[v] = Detector(Catalog::thesis_default(), o)
                     .detect(render_view(scene, v).image);
      }
      FramePoses f = loc.locate(det[0], det[1]);
      frames.push_back(f.targets.size() == 1 ? std::optional(f) : std::nullopt);
    }
  }
};

const Sequence &sequence() {
  static const Sequence s;
  return s;
}

struct Jumps {
  int located = 0, compared = 0, jumps = 0;
  double worst_deg = 0; // |published change - true change|, worst frame
};

// Compares each frame's rotation change with the truth's; the rendered
// world is the left camera frame, which is the Locator's reference here.
Jumps measure(bool continuity, ContinuityStats *cs = nullptr) {
  const Sequence &s = sequence();
  PoseContinuity follow(Catalog::thesis_default());
  Jumps j;
  std::optional<Eigen::Matrix3d> prev;
  for (int k = 0; k < kFrames; ++k) {
    if (!s.frames[k]) {
      prev.reset();
      continue;
    }
    FramePoses f = *s.frames[k];
    if (continuity)
      follow.apply(f, cs);
    ++j.located;
    const Eigen::Matrix3d R = f.targets[0].rotation();
    if (prev) {
      const double change = angle_deg(*prev, R);
      const double truth =
          angle_deg(true_pose(k - 1).linear(), true_pose(k).linear());
      const double err = std::abs(change - truth);
      ++j.compared;
      j.worst_deg = std::max(j.worst_deg, err);
      j.jumps += err > 0.1;
    }
    prev = R;
  }
  return j;
}

} // namespace

TEST(PoseContinuity, TurningTargetKeepsItsLabelling) {
  ContinuityStats cs;
  const Jumps rule = measure(false);
  const Jumps kept = measure(true, &cs);
  std::printf("[ figures  ] 360 deg turn over %d frames: located %d; rule: "
              "%d jumps (worst %.1f deg); continuity: %d jumps (worst %.3f "
              "deg), %d continued, %d started, %d half-turned\n",
              kFrames, kept.located, rule.jumps, rule.worst_deg, kept.jumps,
              kept.worst_deg, cs.continued, cs.started, cs.turned);
  // 116 of 120: in frames 14-17 (in-plane 42-51 deg, tilt 13-15 deg) the
  // right view misses the target (two model lines "missing-edge"), a
  // detector recall limit; the gap of 4 frames is shorter than
  // max_gap_frames, so the labelling is kept across it.
  EXPECT_GE(kept.located, 116);
  EXPECT_GE(rule.jumps, 2); // the rule's boundary is crossed twice a turn
  EXPECT_GT(rule.worst_deg, 170.0);
  EXPECT_EQ(kept.jumps, 0);
  EXPECT_LE(kept.worst_deg, 0.1);
  EXPECT_EQ(cs.started, 1);
}

TEST(PoseContinuity, SymmetryNamesTheFirstRule) {
  const Sequence &s = sequence();
  PoseContinuity follow(Catalog::thesis_default());
  FramePoses a = *s.frames[0], b = *s.frames[1];
  follow.apply(a);
  follow.apply(b);
  EXPECT_EQ(a.targets[0].symmetry, "x-toward-reference-+x");
  EXPECT_EQ(b.targets[0].symmetry, "continued:x-toward-reference-+x");
}

TEST(PoseContinuity, LostTargetOrResetStartsFromTheRule) {
  const Sequence &s = sequence();
  ContinuityOptions o;
  o.max_gap_frames = 2;
  PoseContinuity follow(Catalog::thesis_default(), o);
  FramePoses a = *s.frames[0];
  follow.apply(a);
  FramePoses empty;
  empty.reference = a.reference;
  for (int k = 0; k < 3; ++k)
    follow.apply(empty);
  FramePoses b = *s.frames[1];
  follow.apply(b);
  EXPECT_EQ(b.targets[0].symmetry, "x-toward-reference-+x");
  FramePoses c = *s.frames[2];
  follow.reset();
  follow.apply(c);
  EXPECT_EQ(c.targets[0].symmetry, "x-toward-reference-+x");
}

TEST(PoseContinuity, HalfTurnTwiceIsTheIdentity) {
  TargetPose p = sequence().frames[5]->targets[0];
  const TargetPose q0 = p;
  half_turn_pose(p, TargetGeometry{});
  EXPECT_NEAR(angle_deg(p.rotation(), q0.rotation()), 180.0, 1e-9);
  EXPECT_EQ(p.vertices_mm[0], q0.vertices_mm[TargetGeometry::kHalfTurn[0]]);
  half_turn_pose(p, TargetGeometry{});
  EXPECT_LT(angle_deg(p.rotation(), q0.rotation()), 1e-9);
  EXPECT_NEAR(p.angle_deg, q0.angle_deg, 1e-9);
}
