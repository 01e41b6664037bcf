// The Locator publishes a pose only when it passes its own checks. Corrupted
// detections (a vertex moved in one view, a wrong labelling, the right view
// shifted along the epipolar line, NaN vertices, duplicated ids) must give
// either no pose, with the reason counted in LocateStats and in
// FramePoses::rejected, or a pose that is still right.
#include "poscom/core/facing_pose.h"
#include "poscom/stereo/locator.h"
#include "stereo_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace poscom;

namespace {

// Facing the rig (target z toward -z of the left camera), tilted about y.
Eigen::Isometry3d facing(Eigen::Vector3d p, double inplane_deg,
                         double tilt_deg) {
  return facing_pose(p, inplane_deg, 0, tilt_deg);
}

struct Scene {
  std::shared_ptr<const StereoModel> model =
      std::make_shared<PinholeStereoModel>(
          test::make_rig(300, 1500, 1280, 1024, -0.05));
  Locator locator{model, Catalog::thesis_default()};
  Eigen::Isometry3d T = facing({40, -30, 1000}, 25, 15);
  ViewDetections left, right;
  Scene() {
    left.targets = {test::projected_detection(*model, 0, 4, T)};
    right.targets = {test::projected_detection(*model, 1, 4, T)};
  }
};

int rejections(const LocateStats &s) {
  return s.match.unmatched_left + s.rejected_total();
}

double g_worst_mm = 0, g_worst_deg = 0;

// Position error (mm) and rotation error (deg, modulo the half turn) of a
// published pose against the truth.
void pose_error(const TargetPose &p, const Eigen::Isometry3d &T, double &mm,
                double &deg) {
  mm = (p.position_mm() - T.translation()).norm();
  Eigen::Matrix3d R = T.linear();
  const double a = Eigen::AngleAxisd(R.transpose() * p.rotation()).angle();
  R = R * Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const double b = Eigen::AngleAxisd(R.transpose() * p.rotation()).angle();
  deg = std::min(a, b) * 180 / M_PI;
}

// What a corrupted frame may give: nothing (reason counted, per frame too)
// or a pose within max_mm and max_deg of the truth.
void expect_no_wrong_pose(const Scene &s, const FramePoses &out,
                          const LocateStats &st, bool expect_rejected,
                          double max_mm = 1.0, double max_deg = 0.5) {
  for (const auto &p : out.targets) {
    double mm = 0, deg = 0;
    pose_error(p, s.T, mm, deg);
    g_worst_mm = std::max(g_worst_mm, mm);
    g_worst_deg = std::max(g_worst_deg, deg);
    EXPECT_LT(mm, max_mm) << "wrong pose published, id " << p.id;
    EXPECT_LT(deg, max_deg) << "wrong pose published, id " << p.id;
    EXPECT_TRUE(std::isfinite(p.rms_mm) && std::isfinite(p.reprojection_px));
  }
  if (expect_rejected) {
    EXPECT_TRUE(out.targets.empty());
    EXPECT_GE(rejections(st), 1);
  }
  EXPECT_EQ(st.located, int(out.targets.size()));
}

} // namespace

TEST(LocatorChecks, CleanFramePublishes) {
  Scene s;
  LocateStats st;
  const auto out = s.locator.locate(s.left, s.right, &st);
  ASSERT_EQ(out.targets.size(), 1u);
  EXPECT_TRUE(out.rejected.empty());
  expect_no_wrong_pose(s, out, st, false);
}

TEST(LocatorChecks, OneVertexMovedFivePxInOneView) {
  // Each vertex, four directions: 32 corrupted frames.
  for (int i = 0; i < 8; ++i)
    for (int dir = 0; dir < 4; ++dir) {
      Scene s;
      const double a = dir * M_PI / 2 + 0.3;
      s.right.targets[0].vertices_px[i] +=
          5.0 * Eigen::Vector2d(std::cos(a), std::sin(a));
      LocateStats st;
      const auto out = s.locator.locate(s.left, s.right, &st);
      SCOPED_TRACE("vertex " + std::to_string(i) + " dir " +
                   std::to_string(dir));
      expect_no_wrong_pose(s, out, st, true);
    }
}

TEST(LocatorChecks, VertexMovedAlongEpipolarLineIsCaughtByTheModelFit) {
  // Moving one right-view vertex along its epipolar line keeps the
  // triangulation residual at 0: only the model fit can notice.
  for (int i : {0, 3, 5}) {
    Scene s;
    const auto v = TargetGeometry{}.vertices_mm();
    // Depth of this vertex 60 mm farther: a point on the same left ray.
    const Eigen::Vector3d X = s.T * v[i];
    s.right.targets[0].vertices_px[i] = *s.model->project(1, X * 1.06);
    LocateStats st;
    const auto out = s.locator.locate(s.left, s.right, &st);
    SCOPED_TRACE("vertex " + std::to_string(i));
    expect_no_wrong_pose(s, out, st, true);
    EXPECT_EQ(st.rejected(LocateRejection::kRms) +
                  st.rejected(LocateRejection::kReprojection) +
                  st.rejected(LocateRejection::kVertexReprojection),
              1);
    ASSERT_EQ(out.rejected.size(), 1u);
    EXPECT_EQ(out.rejected[0].id, 4);
  }
}

TEST(LocatorChecks, RightViewShiftedAlongEpipolarLines) {
  // All right vertices from the target scaled about the left camera: the
  // same left image, consistent epipolar geometry, a wrong depth.
  for (double scale : {0.9, 0.95, 1.05, 1.1, 1.3}) {
    Scene s;
    const auto v = TargetGeometry{}.vertices_mm();
    for (int i = 0; i < 8; ++i)
      s.right.targets[0].vertices_px[i] =
          *s.model->project(1, scale * (s.T * v[i]));
    LocateStats st;
    const auto out = s.locator.locate(s.left, s.right, &st);
    SCOPED_TRACE("scale " + std::to_string(scale));
    expect_no_wrong_pose(s, out, st, true);
    EXPECT_EQ(st.rejected(LocateRejection::kRms) +
                  st.rejected(LocateRejection::kReprojection) +
                  st.rejected(LocateRejection::kVertexReprojection),
              1);
  }
}

TEST(LocatorChecks, WrongLabellings) {
  // Permutations that are neither the identity nor the half turn: stripes
  // swapped, mirrored, rotated by one vertex.
  const std::array<std::array<int, 8>, 4> perms{{{4, 5, 6, 7, 0, 1, 2, 3},
                                                 {3, 2, 1, 0, 7, 6, 5, 4},
                                                 {1, 2, 3, 0, 5, 6, 7, 4},
                                                 {0, 1, 2, 3, 5, 4, 7, 6}}};
  for (size_t k = 0; k < perms.size(); ++k) {
    Scene s;
    const auto orig = s.right.targets[0].vertices_px;
    for (int i = 0; i < 8; ++i)
      s.right.targets[0].vertices_px[i] = orig[perms[k][i]];
    LocateStats st;
    const auto out = s.locator.locate(s.left, s.right, &st);
    SCOPED_TRACE("permutation " + std::to_string(k));
    expect_no_wrong_pose(s, out, st, true);
  }
}

TEST(LocatorChecks, NanAndInfVertices) {
  for (double bad : {std::nan(""), double(INFINITY), -double(INFINITY)})
    for (int view = 0; view < 2; ++view) {
      Scene s;
      (view ? s.right : s.left).targets[0].vertices_px[6].y() = bad;
      LocateStats st;
      const auto out = s.locator.locate(s.left, s.right, &st);
      expect_no_wrong_pose(s, out, st, true);
      EXPECT_EQ(st.rejected(LocateRejection::kInvalidDetection), 1);
    }
  Scene s;
  s.left.targets[0].center_px.x() = std::nan("");
  LocateStats st;
  EXPECT_TRUE(s.locator.locate(s.left, s.right, &st).targets.empty());
  EXPECT_EQ(st.rejected(LocateRejection::kInvalidDetection), 1);
}

TEST(LocatorChecks, DuplicatedIds) {
  // The same id detected twice in the left view at the same place (a
  // detector double hit): one pose, the duplicate counted, never two.
  {
    Scene s;
    s.left.targets.push_back(s.left.targets[0]);
    LocateStats st;
    const auto out = s.locator.locate(s.left, s.right, &st);
    ASSERT_EQ(out.targets.size(), 1u);
    EXPECT_EQ(st.duplicate_ids, 1);
    EXPECT_EQ(st.match.unmatched_left, 1);
    expect_no_wrong_pose(s, out, st, false);
  }
  // Two physical targets with one id (a catalog mix-up): both right, each
  // paired with its own instance by the epipolar constraint.
  {
    Scene s;
    const Eigen::Isometry3d T2 = facing({-250, 60, 1300}, -40, -10);
    s.left.targets.push_back(test::projected_detection(*s.model, 0, 4, T2));
    s.right.targets.insert(s.right.targets.begin(),
                           test::projected_detection(*s.model, 1, 4, T2));
    LocateStats st;
    const auto out = s.locator.locate(s.left, s.right, &st);
    ASSERT_EQ(out.targets.size(), 2u);
    EXPECT_EQ(st.duplicate_ids, 2);
    for (const auto &p : out.targets) {
      const double d1 = (p.position_mm() - s.T.translation()).norm();
      const double d2 = (p.position_mm() - T2.translation()).norm();
      EXPECT_LT(std::min(d1, d2), 1e-3);
    }
  }
  // One id in the left view, the other instance only in the right view:
  // their epipolar mismatch keeps them apart, nothing is published.
  {
    Scene s;
    const Eigen::Isometry3d T2 = facing({-250, 60, 1300}, -40, -10);
    s.right.targets = {test::projected_detection(*s.model, 1, 4, T2)};
    LocateStats st;
    const auto out = s.locator.locate(s.left, s.right, &st);
    expect_no_wrong_pose(s, out, st, true);
    EXPECT_EQ(st.match.unmatched_left, 1);
  }
}

TEST(LocatorChecks, RandomCorruptionNeverPublishesAWrongPose) {
  // Seeded: 400 frames, each with 1..3 vertices moved by 2..20 px in a
  // random view. Count what was published; every published pose is right.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int published = 0, rejected = 0;
  for (int f = 0; f < 400; ++f) {
    Scene s;
    const int n = 1 + int(u(rng) * 3);
    for (int k = 0; k < n; ++k) {
      auto &d = (u(rng) < 0.5 ? s.left : s.right).targets[0];
      const double a = u(rng) * 2 * M_PI, r = 2 + 18 * u(rng);
      d.vertices_px[int(u(rng) * 8) % 8] +=
          r * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    LocateStats st;
    const auto out = s.locator.locate(s.left, s.right, &st);
    // A vertex moved by up to max_vertex_reprojection_px (2 px) passes the
    // checks by design; on this 76 mm target at 1 m that tilts the pose by
    // up to ~1.3 deg (measured 1.27). Wrong = beyond that.
    expect_no_wrong_pose(s, out, st, false, 1.0, 1.5);
    published += int(out.targets.size());
    rejected += out.targets.empty() && rejections(st) >= 1;
  }
  EXPECT_EQ(published + rejected, 400);
  std::printf("random corruption: %d published (all right), %d rejected; "
              "worst published error %.3f mm %.3f deg\n",
              published, rejected, g_worst_mm, g_worst_deg);
}
