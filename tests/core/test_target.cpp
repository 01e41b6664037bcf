#include "poscom/core/target.h"

#include <gtest/gtest.h>

using namespace poscom;

TEST(Target, VertexOrderIsTheContract) {
  const TargetGeometry g; // w 25.4, L 50.8, g 25.4
  const auto v = g.vertices_2d_mm();
  const double w = 25.4, h = 25.4, gg = 12.7;
  const double expect[8][2] = {{-gg - w, -h}, {-gg, -h}, {-gg, h},
                               {-gg - w, h},  {gg, -h},  {gg + w, -h},
                               {gg + w, h},   {gg, h}};
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(v[i].x(), expect[i][0]) << i;
    EXPECT_DOUBLE_EQ(v[i].y(), expect[i][1]) << i;
  }
}

TEST(Target, HalfTurnMapsVerticesOntoEachOther) {
  const TargetGeometry g;
  const auto v = g.vertices_2d_mm();
  for (int i = 0; i < 8; ++i)
    EXPECT_TRUE(v[TargetGeometry::kHalfTurn[i]].isApprox(-v[i])) << i;
}

TEST(Target, EachStripeIsCounterClockwiseFromPlusZ) {
  const auto v = TargetGeometry().vertices_2d_mm();
  for (int s = 0; s < 2; ++s) {
    double area2 = 0;
    for (int k = 0; k < 4; ++k) {
      const auto &a = v[4 * s + k], &b = v[4 * s + (k + 1) % 4];
      area2 += a.x() * b.y() - a.y() * b.x();
    }
    EXPECT_GT(area2, 0) << "stripe " << s;
  }
}

TEST(Target, Regions) {
  const TargetGeometry g;
  EXPECT_EQ(classify_target_point(g, 0, 0), TargetRegion::kGap);
  EXPECT_EQ(classify_target_point(g, -25, 0), TargetRegion::kStripe);
  EXPECT_EQ(classify_target_point(g, 25, 10), TargetRegion::kStripe);
  EXPECT_EQ(classify_target_point(g, 0, 30), TargetRegion::kSurround);
  EXPECT_EQ(classify_target_point(g, 0, 60), TargetRegion::kOffCard);
}
