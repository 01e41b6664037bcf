// The default cell: seven thesis targets in view of both cameras, apart.
#include "poscom/core/catalog.h"
#include "poscom/render/scene.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace poscom {
namespace {

/// Outline of a card in one view (projected corners, sampled along sides).
std::vector<cv::Point2f> card_outline(const Scene &s, const RenderTarget &t,
                                      int view) {
  const TargetGeometry &g = t.geometry;
  const double hx = g.total_width_mm() / 2 + g.margin_mm,
               hy = g.stripe_length_mm / 2 + g.margin_mm;
  const Eigen::Vector2d c[4] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
  std::vector<cv::Point2f> out;
  const Eigen::Isometry3d T = s.cameras[view].T_cam_world * t.T_world_target;
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector2d p =
          c[side] + (c[(side + 1) % 4] - c[side]) * (k / 8.0);
      const auto px = s.cameras[view].intrinsics.project(
          T * Eigen::Vector3d(p.x(), p.y(), 0));
      out.emplace_back(float(px->x()), float(px->y()));
    }
  return out;
}

TEST(DefaultCell, RigAndCatalog) {
  const Scene s = make_default_cell();
  ASSERT_EQ(s.cameras.size(), 2u);
  for (const auto &c : s.cameras) {
    EXPECT_EQ(c.intrinsics.width, 1280);
    EXPECT_EQ(c.intrinsics.height, 1024);
    EXPECT_NEAR(c.intrinsics.K(0, 0), 1500, 20);
    EXPECT_NEAR(c.intrinsics.D[0], -0.05, 0.01);
  }
  EXPECT_TRUE(s.cameras[0].T_cam_world.isApprox(Eigen::Isometry3d::Identity()));
  const Eigen::Isometry3d T = right_from_left(s);
  // Right camera centre at x = +300 mm in the left frame.
  EXPECT_NEAR((T.inverse().translation() - Eigen::Vector3d(300, 0, 0)).norm(),
              0, 1e-9);
  // Its optical axis passes within 1 mm of (0, 0, 1000).
  const Eigen::Vector3d p = T * Eigen::Vector3d(0, 0, 1000);
  EXPECT_NEAR(p.head<2>().norm(), 0, 1.0);
  const Catalog cat = Catalog::thesis_default();
  ASSERT_EQ(s.targets.size(), cat.size());
  for (size_t i = 0; i < cat.size(); ++i) {
    EXPECT_EQ(s.targets[i].id, cat.entries()[i].id);
    EXPECT_DOUBLE_EQ(s.targets[i].ratio, cat.entries()[i].ratio);
    const double z = s.targets[i].T_world_target.translation().z();
    EXPECT_GE(z, 900);
    EXPECT_LE(z, 1100);
    // Tilt: angle between the card normal and the direction to the rig.
    const Eigen::Vector3d n = s.targets[i].T_world_target.linear().col(2);
    const double tilt = std::acos(-n.z()) * 180 / M_PI;
    EXPECT_LE(tilt, 32);
  }
}

TEST(DefaultCell, AllTargetsInBothViewsWithoutOverlap) {
  for (int frame = 0; frame < 120; ++frame) {
    const Scene s = cell_at_frame(make_default_cell(), frame);
    for (int view = 0; view < 2; ++view) {
      const auto truth = project_truth(s, view);
      for (const auto &t : truth)
        EXPECT_TRUE(t.in_view)
            << "frame " << frame << " view " << view << " id " << t.id;
      for (size_t i = 0; i < s.targets.size(); ++i)
        for (size_t j = i + 1; j < s.targets.size(); ++j) {
          std::vector<cv::Point2f> inter;
          const float a = cv::intersectConvexConvex(
              card_outline(s, s.targets[i], view),
              card_outline(s, s.targets[j], view), inter);
          EXPECT_LE(a, 0.0f)
              << "frame " << frame << " view " << view << " cards "
              << s.targets[i].id << ", " << s.targets[j].id;
        }
    }
  }
}

TEST(DefaultCell, EffectorMovesSmoothlyOthersStay) {
  const Scene base = make_default_cell();
  const Scene f0 = cell_at_frame(base, 0);
  for (size_t i = 0; i < base.targets.size(); ++i)
    EXPECT_TRUE(f0.targets[i].T_world_target.isApprox(
        base.targets[i].T_world_target, 1e-12));
  int moved = 0;
  for (int f = 1; f < 120; ++f) {
    const Scene a = cell_at_frame(base, f - 1), b = cell_at_frame(base, f);
    EXPECT_EQ(b.conditions.seed, base.conditions.seed + uint64_t(f));
    for (size_t i = 0; i < base.targets.size(); ++i) {
      const double step = (a.targets[i].T_world_target.translation() -
                           b.targets[i].T_world_target.translation())
                              .norm();
      if (base.targets[i].id == kEffectorTargetId) {
        EXPECT_GT(step, 0.0);
        EXPECT_LT(step, 6.0); // smooth: a few mm per frame
        ++moved;
      } else {
        EXPECT_EQ(step, 0.0);
      }
    }
  }
  EXPECT_EQ(moved, 119);
}

} // namespace
} // namespace poscom
