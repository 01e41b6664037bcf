// Geometry of the renderer: edges exactly where projection puts them,
// truth equal to cv::projectPoints, back sides, occlusion, horizons.
#include "render_test_util.h"

#include "poscom/core/error.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cstdio>

namespace poscom {
namespace {

using test::clean_conditions;
using test::test_camera;
using test::test_target;

struct EdgeCase {
  const char *name;
  double k1;
  Eigen::Vector3d position_mm;
  double inplane_deg, tilt_x_deg, tilt_y_deg;
};

/// A straight stripe edge in the target plane: base + t dir, |t| <= half,
/// scanned across image axis `along` (0: along rows for near-vertical
/// edges, 1: down columns for near-horizontal ones); `bright_first` when
/// the bright side comes first along that axis.
struct PlaneEdge {
  Eigen::Vector2d base, dir;
  double half;
  int along;
  bool bright_first;
};

Eigen::Vector2d project_plane(const RenderCamera &cam,
                              const Eigen::Isometry3d &T,
                              const Eigen::Vector2d &p) {
  return *cam.intrinsics.project(T * Eigen::Vector3d(p.x(), p.y(), 0));
}

/// Image coordinate (along `e.along`) where the projected edge crosses the
/// line {other coordinate = line}, by bisection on the edge parameter.
double analytic_crossing(const RenderCamera &cam, const Eigen::Isometry3d &T,
                         const PlaneEdge &e, double line) {
  const int other = 1 - e.along;
  auto f = [&](double t) {
    return project_plane(cam, T, e.base + t * e.dir)[other] - line;
  };
  double a = -e.half, b = e.half, fa = f(a);
  for (int it = 0; it < 200 && b - a > 1e-13; ++it) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return project_plane(cam, T, e.base + 0.5 * (a + b) * e.dir)[e.along];
}

struct EdgeErrors {
  double rms = 0, max = 0;
  int lines = 0;
};

/// Integrals across the stripe edges of the target (the 4 long edges by
/// rows, the 4 short ones by columns) from `image` normalised by the bright
/// and dark levels: sum of the normalised step = edge - window start.
template <typename Pixel>
EdgeErrors measure_edges(const Scene &s, const cv::Mat &image, double bright,
                         double dark) {
  const RenderTarget &t = s.targets[0];
  const RenderCamera &cam = s.cameras[0];
  const Eigen::Isometry3d T = cam.T_cam_world * t.T_world_target;
  const TargetGeometry &g = t.geometry;
  const double w = g.stripe_width_mm, gap = g.gap_mm / 2,
               hl = g.stripe_length_mm / 2;
  const Eigen::Vector2d ex(1, 0), ey(0, 1);
  // Seen face-on with small in-plane turns: target x right, y up.
  std::vector<PlaneEdge> edges = {{{-gap - w, 0}, ey, hl, 0, true},
                                  {{-gap, 0}, ey, hl, 0, false},
                                  {{gap, 0}, ey, hl, 0, true},
                                  {{gap + w, 0}, ey, hl, 0, false}};
  for (double xc : {-gap - w / 2, gap + w / 2}) {
    edges.push_back({{xc, hl}, ex, w / 2, 1, true});   // surround above
    edges.push_back({{xc, -hl}, ex, w / 2, 1, false}); // surround below
  }
  EdgeErrors e;
  double sum2 = 0;
  const int half_window = 12;
  for (const PlaneEdge &edge : edges) {
    // Lines crossing the middle 70 % of the edge.
    const int other = 1 - edge.along;
    const double la =
        project_plane(cam, T, edge.base - 0.7 * edge.half * edge.dir)[other];
    const double lb =
        project_plane(cam, T, edge.base + 0.7 * edge.half * edge.dir)[other];
    for (int line = int(std::ceil(std::min(la, lb)));
         line <= int(std::floor(std::max(la, lb))); ++line) {
      const double truth = analytic_crossing(cam, T, edge, line);
      const int a = int(std::lround(truth)) - half_window;
      const int b = int(std::lround(truth)) + half_window;
      double sum = 0;
      for (int i = a; i <= b; ++i) {
        const Pixel v = edge.along == 0 ? image.at<Pixel>(line, i)
                                        : image.at<Pixel>(i, line);
        const double n = (double(v) - dark) / (bright - dark);
        sum += edge.bright_first ? n : 1 - n;
      }
      const double err = (a - 0.5 + sum) - truth;
      sum2 += err * err;
      e.max = std::max(e.max, std::abs(err));
      ++e.lines;
    }
  }
  e.rms = std::sqrt(sum2 / std::max(1, e.lines));
  return e;
}

class EdgePlacement : public ::testing::TestWithParam<EdgeCase> {};

TEST_P(EdgePlacement, LineIntegralFindsProjectedEdgeWithin5mpx) {
  const EdgeCase &c = GetParam();
  Scene s;
  s.cameras = {test_camera(c.k1)};
  s.targets = {test_target(
      1, 0.4,
      facing_pose(c.position_mm, c.inplane_deg, c.tilt_x_deg, c.tilt_y_deg))};
  s.conditions = clean_conditions();
  const RenderedView v = render_view(s, 0);
  const double card = s.targets[0].card_reflectance;
  const EdgeErrors lin = measure_edges<float>(s, v.linear, card, card * 0.4);
  const EdgeErrors q16 =
      measure_edges<uint16_t>(s, v.image, 65535 * card, 65535 * card * 0.4);
  std::printf(
      "[edge %s] lines %d  float: rms %.6f max %.6f px  16-bit: rms %.6f "
      "max %.6f px\n",
      c.name, lin.lines, lin.rms, lin.max, q16.rms, q16.max);
  EXPECT_GT(lin.lines, 100);
  EXPECT_LE(lin.max, 0.005);
  EXPECT_LE(q16.max, 0.005);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, EdgePlacement,
    ::testing::Values(
        EdgeCase{"plain", 0.0, {30, -20, 1000}, 3, 0, 0},
        EdgeCase{"distorted_tilted", -0.2, {260, -190, 900}, 6, 15, 25},
        EdgeCase{"distorted_corner", -0.2, {-380, 300, 1100}, -8, -20, -30}),
    [](const auto &info) { return std::string(info.param.name); });

TEST(ProjectTruth, MatchesCvProjectPoints) {
  Scene s;
  s.cameras = {test_camera(-0.2)};
  s.cameras[0].intrinsics.D << -0.2, 0.05, 0.001, -0.0015, 0.01;
  s.cameras[0].T_cam_world.translation() = Eigen::Vector3d(12, -7, 30);
  s.cameras[0].T_cam_world.linear() =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  s.targets = {
      test_target(1, 0.3, facing_pose({-200, 150, 950}, 40, 20, -25)),
      test_target(2, 0.5, facing_pose({250, -100, 1100}, -70, -10, 30))};
  const auto truth = project_truth(s, 0);
  ASSERT_EQ(truth.size(), 2u);
  cv::Mat K, D;
  cv::eigen2cv(s.cameras[0].intrinsics.K, K);
  cv::eigen2cv(Eigen::Matrix<double, 5, 1>(s.cameras[0].intrinsics.D), D);
  double worst = 0;
  for (size_t i = 0; i < 2; ++i) {
    const Eigen::Isometry3d T =
        s.cameras[0].T_cam_world * s.targets[i].T_world_target;
    cv::Mat R, rvec, tvec;
    cv::eigen2cv(Eigen::Matrix3d(T.linear()), R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(Eigen::Vector3d(T.translation()), tvec);
    std::vector<cv::Point3d> obj;
    for (const auto &v : s.targets[i].geometry.vertices_mm())
      obj.emplace_back(v.x(), v.y(), v.z());
    obj.emplace_back(0, 0, 0);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, rvec, tvec, K, D, img);
    for (int k = 0; k < 8; ++k)
      worst = std::max(
          worst, (truth[i].vertices_px[k] - Eigen::Vector2d(img[k].x, img[k].y))
                     .norm());
    worst = std::max(
        worst,
        (truth[i].center_px - Eigen::Vector2d(img[8].x, img[8].y)).norm());
    EXPECT_TRUE(truth[i].in_view);
    EXPECT_TRUE(truth[i].facing);
    EXPECT_EQ(truth[i].id, s.targets[i].id);
  }
  std::printf("[truth] max |project_truth - cv::projectPoints| = %.3g px\n",
              worst);
  EXPECT_LE(worst, 1e-6);
}

TEST(ProjectTruth, OutOfImageAndBackFacingAreNotInView) {
  Scene s;
  s.cameras = {test_camera()};
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  back.translation() = Eigen::Vector3d(0, 0, 1000); // +z away from the camera
  s.targets = {test_target(1, 0.3, facing_pose({420, 0, 1000}, 0)),
               test_target(2, 0.3, back)};
  const auto truth = project_truth(s, 0);
  EXPECT_FALSE(truth[0].in_view); // right stripe leaves the image
  EXPECT_TRUE(truth[0].facing);
  EXPECT_FALSE(truth[1].in_view);
  EXPECT_FALSE(truth[1].facing);
}

TEST(RenderView, InteriorLevelsAreExactReflectances) {
  Scene s;
  s.cameras = {test_camera()};
  s.targets = {test_target(1, 0.25, facing_pose({0, 0, 1000}, 0))};
  s.conditions = clean_conditions();
  const RenderedView v = render_view(s, 0);
  const auto &tr = v.truth[0];
  // Stripe 0 centre, gap centre, surround above the stripes, background.
  const Eigen::Vector2d s0 = 0.25 * (tr.vertices_px[0] + tr.vertices_px[1] +
                                     tr.vertices_px[2] + tr.vertices_px[3]);
  auto at = [&](const Eigen::Vector2d &p) {
    return v.linear.at<float>(int(std::lround(p.y())), int(std::lround(p.x())));
  };
  EXPECT_NEAR(at(s0), 0.85 * 0.25, 1e-6);
  EXPECT_NEAR(at(tr.center_px), 0.85, 1e-6);
  EXPECT_NEAR(at(tr.center_px + Eigen::Vector2d(0, -60)), 0.85, 1e-6);
  EXPECT_NEAR(v.linear.at<float>(5, 5), 0.35, 1e-6);
  EXPECT_EQ(v.image.type(), CV_16UC1);
  EXPECT_GT(v.stats.pixels_clipped, 0);
  EXPECT_GT(v.stats.pixels_visited, v.stats.pixels_clipped);
}

TEST(RenderView, LightOnDarkSwapsStripeAndSurround) {
  Scene s;
  s.cameras = {test_camera()};
  s.targets = {test_target(1, 0.25, facing_pose({0, 0, 1000}, 0))};
  s.targets[0].polarity = Polarity::kLightOnDark;
  s.conditions = clean_conditions();
  const RenderedView v = render_view(s, 0);
  const auto &tr = v.truth[0];
  const Eigen::Vector2d s0 = 0.25 * (tr.vertices_px[0] + tr.vertices_px[1] +
                                     tr.vertices_px[2] + tr.vertices_px[3]);
  auto at = [&](const Eigen::Vector2d &p) {
    return v.linear.at<float>(int(std::lround(p.y())), int(std::lround(p.x())));
  };
  EXPECT_NEAR(at(s0), 0.85, 1e-6);
  EXPECT_NEAR(at(tr.center_px), 0.85 * 0.25, 1e-6);
  EXPECT_NEAR(at(tr.center_px + Eigen::Vector2d(0, -60)), 0.85 * 0.25, 1e-6);
}

TEST(RenderView, BadTargetThrowsNamingIt) {
  Scene s;
  s.cameras = {test_camera()};
  s.targets = {test_target(7, 1.5, facing_pose({0, 0, 1000}, 0))};
  try {
    render_view(s, 0);
    FAIL() << "no throw";
  } catch (const Error &e) {
    EXPECT_EQ(std::string(e.what()), "target 7: ratio: must be in (0, 1]");
  }
}

TEST(RenderView, BackOfCardIsUniformCard) {
  Scene s;
  s.cameras = {test_camera()};
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  back.translation() = Eigen::Vector3d(0, 0, 1000);
  s.targets = {test_target(1, 0.2, back)};
  s.conditions = clean_conditions();
  const RenderedView v = render_view(s, 0);
  // The card spans +-63.5 mm x +-50.8 mm: +-95 x +-76 px at f 1500, 1 m.
  const cv::Rect inner(640 - 85, 512 - 66, 170, 132);
  double lo, hi;
  cv::minMaxLoc(v.linear(inner), &lo, &hi);
  EXPECT_NEAR(lo, 0.85, 1e-6);
  EXPECT_NEAR(hi, 0.85, 1e-6);
  EXPECT_FALSE(v.truth[0].in_view);
}

TEST(RenderView, NearerCardWinsRegardlessOfOrder) {
  Scene s;
  s.cameras = {test_camera()};
  RenderTarget far = test_target(1, 0.5, facing_pose({0, 0, 1000}, 0));
  RenderTarget near = test_target(2, 0.2, facing_pose({20, 10, 700}, 90));
  s.conditions = clean_conditions();
  for (int order = 0; order < 2; ++order) {
    s.targets = order == 0 ? std::vector<RenderTarget>{far, near}
                           : std::vector<RenderTarget>{near, far};
    const RenderedView v = render_view(s, 0);
    const auto &tn = v.truth[order == 0 ? 1 : 0];
    const auto &tf = v.truth[order == 0 ? 0 : 1];
    const Eigen::Vector2d s0 = 0.25 * (tn.vertices_px[0] + tn.vertices_px[1] +
                                       tn.vertices_px[2] + tn.vertices_px[3]);
    const Eigen::Vector2d f0 = 0.25 * (tf.vertices_px[0] + tf.vertices_px[1] +
                                       tf.vertices_px[2] + tf.vertices_px[3]);
    auto at = [&](const Eigen::Vector2d &p) {
      return v.linear.at<float>(int(std::lround(p.y())),
                                int(std::lround(p.x())));
    };
    EXPECT_NEAR(at(s0), 0.85 * 0.2, 1e-6) << "order " << order;
    // The far target's stripe 0 centre lies under the near card.
    EXPECT_NEAR(at(f0), 0.85, 1e-6) << "order " << order;
  }
}

/// Reflectance of target t where the pixel ray `xn` (normalised) meets its
/// plane, and the camera z there; z = inf where it misses the card.
std::pair<double, double> surface_along_ray(const RenderTarget &t,
                                            const Eigen::Vector2d &xn) {
  const Eigen::Vector3d ray(xn.x(), xn.y(), 1);
  const Eigen::Vector3d n = t.T_world_target.linear().col(2);
  const double s = n.dot(t.T_world_target.translation()) / n.dot(ray);
  const Eigen::Vector3d p = t.T_world_target.inverse() * (s * ray);
  const TargetRegion r = classify_target_point(t.geometry, p.x(), p.y());
  if (r == TargetRegion::kOffCard)
    return {0, std::numeric_limits<double>::infinity()};
  return {r == TargetRegion::kStripe ? t.card_reflectance * t.ratio
                                     : t.card_reflectance,
          s};
}

TEST(RenderView, InterpenetratingCardsNearerWinsPerPixel) {
  Scene s;
  s.cameras = {test_camera()};
  s.targets = {test_target(1, 0.5, facing_pose({0, 0, 1000}, 0)),
               test_target(2, 0.2, facing_pose({5, 3, 1000}, 90, 0, 50))};
  s.conditions = clean_conditions();
  const RenderedView v = render_view(s, 0);
  const PinholeCamera &cam = s.cameras[0].intrinsics;
  int checked[2] = {0, 0}; // pixels won by target 0, by target 1
  for (int y = 400; y < 624; y += 3)
    for (int x = 520; x < 760; x += 3) {
      // Only pixels whose whole footprint shows one region of each card.
      std::pair<double, double> first[2];
      bool uniform = true;
      for (int k = 0; k < 5 && uniform; ++k) {
        const Eigen::Vector2d px(x + (k == 0  ? 0
                                      : k % 2 ? -0.5
                                              : 0.5),
                                 y + (k == 0  ? 0
                                      : k < 3 ? -0.5
                                              : 0.5));
        const Eigen::Vector2d xn = *cam.pixel_to_normalized(px);
        for (int t = 0; t < 2; ++t) {
          const auto sr = surface_along_ray(s.targets[t], xn);
          if (k == 0)
            first[t] = sr;
          uniform = uniform && sr.first == first[t].first &&
                    std::isinf(sr.second) == std::isinf(first[t].second);
        }
      }
      if (!uniform || std::isinf(first[0].second) ||
          std::isinf(first[1].second) ||
          std::abs(first[0].second - first[1].second) < 2)
        continue; // near the line where the cards cross
      const int winner = first[0].second < first[1].second ? 0 : 1;
      EXPECT_NEAR(v.linear.at<float>(y, x), first[winner].first, 1e-6)
          << x << "," << y;
      ++checked[winner];
    }
  EXPECT_GT(checked[0], 200);
  EXPECT_GT(checked[1], 200);
  EXPECT_GT(v.stats.pixels_occluded, 1000);
}

TEST(RenderView, CardCrossingTheCameraPlaneStaysFinite) {
  Scene s;
  s.cameras = {test_camera(-0.05)};
  RenderTarget t = test_target(1, 0.4, facing_pose({0, 0, 40}, 0, 0, 80));
  t.geometry.margin_mm = 400; // a big card reaching behind the camera
  s.targets = {t};
  s.conditions = clean_conditions();
  const RenderedView v = render_view(s, 0);
  double lo, hi;
  cv::minMaxLoc(v.linear, &lo, &hi);
  EXPECT_TRUE(cv::checkRange(v.linear));
  EXPECT_GE(lo, 0.85 * 0.4 - 1e-6);
  EXPECT_LE(hi, 0.85 + 1e-6);
  EXPECT_GT(v.stats.pixels_visited, 0);
}

TEST(RenderView, BadViewIndexThrows) {
  Scene s;
  s.cameras = {test_camera()};
  try {
    render_view(s, 1);
    FAIL() << "no throw";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("cameras[1]"), std::string::npos);
  }
}

} // namespace
} // namespace poscom
