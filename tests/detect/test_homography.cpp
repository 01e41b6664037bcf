// The model -> image homography and the target axes drawn from it.
#include "poscom/detect/homography.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace poscom;

namespace {

// A perspective view of the target: rotated, scaled, foreshortened.
Eigen::Matrix3d view_homography() {
  Eigen::Matrix3d H;
  H << 2.1, -0.4, 320, 0.3, 1.9, 240, 4e-4, -2e-4, 1;
  return H;
}

} // namespace

TEST(Homography, TargetAxesFollowTheVertices) {
  const TargetGeometry g;
  const Eigen::Matrix3d H = view_homography();
  std::array<Eigen::Vector2d, TargetGeometry::kVertexCount> px;
  const auto model = g.vertices_2d_mm();
  for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
    px[i] = apply_homography(H, model[i]);
  const double len = g.total_width_mm() / 2;
  const auto axes = target_axes_px(g, px, len);
  ASSERT_TRUE(axes);
  const Eigen::Vector2d want[3] = {apply_homography(H, {0, 0}),
                                   apply_homography(H, {len, 0}),
                                   apply_homography(H, {0, len})};
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(((*axes)[k] - want[k]).norm(), 1e-6) << k;
  // The x axis ends 38 mm along +x: far from the centre in the image.
  EXPECT_GT(((*axes)[1] - (*axes)[0]).norm(), 50.0);
}

TEST(Homography, DegenerateVerticesGiveNoAxes) {
  std::array<Eigen::Vector2d, TargetGeometry::kVertexCount> px;
  px.fill(Eigen::Vector2d(10, 10));
  EXPECT_FALSE(target_axes_px(TargetGeometry{}, px, 30));
  px[3].x() = std::nan("");
  EXPECT_FALSE(target_axes_px(TargetGeometry{}, px, 30));
}
