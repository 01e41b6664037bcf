#include "poscom/render/target_raster.h"

#include "poscom/core/error.h"
#include "poscom/render/corner_grid.h"
#include "poscom/render/polygon_clip.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

/// The regions of one card in target-plane mm.
struct CardRegions {
  AxisRect card, stripe0, stripe1;
  /// The symmetry mark's square; `has_mark` false for a plain target.
  AxisRect mark;
  bool has_mark = false;
};

CardRegions card_regions(const TargetGeometry &g) {
  const double hw = g.total_width_mm() / 2, hl = g.stripe_length_mm / 2;
  const double m = g.margin_mm, gap = g.gap_mm / 2, w = g.stripe_width_mm;
  CardRegions r{{-hw - m, -hl - m, hw + m, hl + m},
                {-gap - w, -hl, -gap, hl},
                {gap, -hl, gap + w, hl}};
  if (g.mark.present()) {
    const double s = g.mark.size_mm / 2;
    r.mark = {g.mark.x_mm - s, g.mark.y_mm - s, g.mark.x_mm + s,
              g.mark.y_mm + s};
    r.has_mark = true;
  }
  return r;
}

// Reflectance of black ink relative to the paper (a laser print's black is
// 3-5 % of the white).
constexpr double kInkReflectance = 0.04;

/// Plane of the target in one camera: target (u, v) = dehomog(Hinv * ray).
struct PlaneMap {
  Eigen::Matrix3d H_inv;
  Eigen::Isometry3d T_cam_target;
  bool facing = false;
};

/// Pixel rectangle [x0, x1] x [y0, y1] (inclusive) that may show the card.
cv::Rect card_pixel_box(const PlaneMap &map, const CardRegions &r,
                        const PinholeCamera &cam) {
  const cv::Rect full(0, 0, cam.width, cam.height);
  // Sample the card outline: distortion bends its edges between corners.
  const int kSamples = 16;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  const Eigen::Vector2d c[4] = {{r.card.x0, r.card.y0},
                                {r.card.x1, r.card.y0},
                                {r.card.x1, r.card.y1},
                                {r.card.x0, r.card.y1}};
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Vector2d p =
          c[side] + (c[(side + 1) % 4] - c[side]) * (double(k) / kSamples);
      const Eigen::Vector3d X =
          map.T_cam_target * Eigen::Vector3d(p.x(), p.y(), 0);
      const auto px = cam.project(X);
      if (!px)
        return full; // part of the card is behind the camera: scan it all
      x0 = std::min(x0, px->x());
      x1 = std::max(x1, px->x());
      y0 = std::min(y0, px->y());
      y1 = std::max(y1, px->y());
    }
  }
  const int margin = 2;
  const int ix0 = std::max(0, int(std::floor(x0)) - margin);
  const int iy0 = std::max(0, int(std::floor(y0)) - margin);
  const int ix1 = std::min(cam.width - 1, int(std::ceil(x1)) + margin);
  const int iy1 = std::min(cam.height - 1, int(std::ceil(y1)) + margin);
  if (ix1 < ix0 || iy1 < iy0)
    return {};
  return {ix0, iy0, ix1 - ix0 + 1, iy1 - iy0 + 1};
}

/// Texture reflectance at target-plane (u, v) mm by bilinear sampling; row 0
/// of the texture is at +y (the top of the card seen from +z, x right).
/// Returns false off the texture.
bool sample_texture(const cv::Mat &tex, double mm_per_px, double u, double v,
                    float *out) {
  const double tx = u / mm_per_px + tex.cols / 2.0 - 0.5;
  const double ty = -v / mm_per_px + tex.rows / 2.0 - 0.5;
  if (tx < -0.5 || ty < -0.5 || tx > tex.cols - 0.5 || ty > tex.rows - 0.5)
    return false;
  const double cx = std::clamp(tx, 0.0, tex.cols - 1.0);
  const double cy = std::clamp(ty, 0.0, tex.rows - 1.0);
  const int x0 = std::min(int(cx), tex.cols - 2 < 0 ? 0 : tex.cols - 2);
  const int y0 = std::min(int(cy), tex.rows - 2 < 0 ? 0 : tex.rows - 2);
  const int x1 = std::min(x0 + 1, tex.cols - 1),
            y1 = std::min(y0 + 1, tex.rows - 1);
  const double fx = cx - x0, fy = cy - y0;
  const float *r0 = tex.ptr<float>(y0), *r1 = tex.ptr<float>(y1);
  *out = float((1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) +
               fy * ((1 - fx) * r1[x0] + fx * r1[x1]));
  return true;
}

/// Mean texture reflectance over the pixel footprint (corners q[0..3] in
/// pixel order 00, 10, 11, 01), by n x n samples bilinear in the quad.
float texture_over_footprint(const cv::Mat &tex, double mm_per_px,
                             const Eigen::Vector2d *q, int n,
                             float card_reflectance) {
  double sum = 0;
  int count = 0;
  for (int sj = 0; sj < n; ++sj) {
    const double b = (sj + 0.5) / n;
    for (int si = 0; si < n; ++si) {
      const double a = (si + 0.5) / n;
      const Eigen::Vector2d p = (1 - b) * ((1 - a) * q[0] + a * q[1]) +
                                b * ((1 - a) * q[3] + a * q[2]);
      float r;
      sum += sample_texture(tex, mm_per_px, p.x(), p.y(), &r)
                 ? r
                 : card_reflectance;
      ++count;
    }
  }
  return float(sum / count);
}

cv::Mat texture_as_float(const RenderTarget &t) {
  if (t.texture.empty())
    return {};
  if (t.texture.channels() != 1)
    throw Error("target " + std::to_string(t.id) +
                ": texture: must be single-channel");
  cv::Mat f;
  const double scale = t.texture.depth() == CV_8U    ? 1.0 / 255
                       : t.texture.depth() == CV_16U ? 1.0 / 65535
                                                     : 1.0;
  t.texture.convertTo(f, CV_32F, scale);
  return f;
}

} // namespace

namespace {

void validate_target(const RenderTarget &target) {
  const std::string what = "target " + std::to_string(target.id);
  if (!target.geometry.valid())
    throw Error(what + ": geometry: sizes must be positive and finite");
  if (!(target.ratio > 0 && target.ratio <= 1))
    throw Error(what + ": ratio: must be in (0, 1]");
  if (!(target.card_reflectance >= 0 && target.card_reflectance <= 1))
    throw Error(what + ": card_reflectance: must be in [0, 1]");
  if (!target.T_world_target.matrix().allFinite())
    throw Error(what + ": T_world_target: must be finite");
}

/// What one card looks like: reflectances of its regions or its texture.
struct CardShader {
  CardRegions regions;
  bool stripes = false; // printed face toward the camera, no texture
  float surround = 0, stripe = 0, back = 0, mark = 0;
  cv::Mat texture;
  double texture_mm_per_px = 0;
  int supersampling = 8;

  CardShader(const RenderTarget &t, bool facing, int ss)
      : regions(card_regions(t.geometry)), supersampling(ss) {
    const float dark = float(t.card_reflectance * t.ratio);
    const float bright = float(t.card_reflectance);
    const bool light_on_dark = t.polarity == Polarity::kLightOnDark;
    surround = light_on_dark ? dark : bright;
    stripe = light_on_dark ? bright : dark;
    back = bright; // plain card stock
    // The mark in full-contrast ink: black on a light card, bare paper on a
    // dark one.
    mark = light_on_dark ? bright : float(t.card_reflectance * kInkReflectance);
    if (facing)
      texture = texture_as_float(t);
    texture_mm_per_px =
        texture.empty() ? 0
        : t.texture_mm_per_px > 0
            ? t.texture_mm_per_px
            : (regions.card.x1 - regions.card.x0) / texture.cols;
    stripes = facing && texture.empty();
  }

  /// Mean reflectance over the covered card part of footprint q (area,
  /// bounding box qb); the caller blends it by the card fraction.
  float surface(const Eigen::Vector2d *q, double area, const AxisRect &qb,
                double f_card, std::vector<Eigen::Vector2d> &sa,
                std::vector<Eigen::Vector2d> &sb, bool *clipped) const {
    if (stripes) {
      const double f_stripe =
          covered_fraction(q, 4, area, qb, regions.stripe0, sa, sb, clipped) +
          covered_fraction(q, 4, area, qb, regions.stripe1, sa, sb, clipped);
      const double f_mark =
          regions.has_mark
              ? covered_fraction(q, 4, area, qb, regions.mark, sa, sb, clipped)
              : 0.0;
      return float((surround * (f_card - f_stripe - f_mark) +
                    stripe * f_stripe + mark * f_mark) /
                   f_card);
    }
    if (!texture.empty())
      return texture_over_footprint(texture, texture_mm_per_px, q,
                                    supersampling, back);
    return back;
  }
};

} // namespace

double target_depth_mm(const RenderTarget &target, const RenderCamera &camera) {
  return (camera.T_cam_world * target.T_world_target).translation().z();
}

void rasterize_target(const RenderTarget &target, const RenderCamera &camera,
                      int supersampling, cv::Mat &reflectance, cv::Mat &depth,
                      RenderStats &stats) {
  validate_target(target);
  const PinholeCamera &cam = camera.intrinsics;
  PlaneMap map;
  map.T_cam_target = camera.T_cam_world * target.T_world_target;
  Eigen::Matrix3d H;
  H << map.T_cam_target.linear().col(0), map.T_cam_target.linear().col(1),
      map.T_cam_target.translation();
  if (std::abs(H.determinant()) < 1e-9 * map.T_cam_target.translation().norm())
    return; // seen exactly edge-on: the card has no area in the image
  map.H_inv = H.inverse();
  map.facing = map.T_cam_target.inverse().translation().z() > 0;
  const CardShader shader(target, map.facing, supersampling);
  const AxisRect &card = shader.regions.card;
  const cv::Rect box = card_pixel_box(map, shader.regions, cam);
  if (box.empty())
    return;
  const CornerGrid grid = map_corners(cam, map.H_inv, box);
  std::vector<Eigen::Vector2d> sa, sb;
  sa.reserve(16);
  sb.reserve(16);
  ++stats.targets_drawn;
  for (int j = 0; j < box.height; ++j) {
    float *row = reflectance.ptr<float>(box.y + j) + box.x;
    float *zrow = depth.ptr<float>(box.y + j) + box.x;
    for (int i = 0; i < box.width; ++i) {
      const size_t k[4] = {
          size_t(j) * grid.cols + i, size_t(j) * grid.cols + i + 1,
          size_t(j + 1) * grid.cols + i + 1, size_t(j + 1) * grid.cols + i};
      if (!(grid.valid[k[0]] && grid.valid[k[1]] && grid.valid[k[2]] &&
            grid.valid[k[3]])) {
        ++stats.pixels_horizon; // footprint crosses the horizon: background
        continue;
      }
      const Eigen::Vector2d q[4] = {grid.uv[k[0]], grid.uv[k[1]], grid.uv[k[2]],
                                    grid.uv[k[3]]};
      const AxisRect qb = bounding_box(q, 4);
      if (qb.x1 <= card.x0 || qb.x0 >= card.x1 || qb.y1 <= card.y0 ||
          qb.y0 >= card.y1)
        continue; // footprint misses the card
      ++stats.pixels_visited;
      const float z = 0.25f * (grid.z_mm[k[0]] + grid.z_mm[k[1]] +
                               grid.z_mm[k[2]] + grid.z_mm[k[3]]);
      if (z > zrow[i]) {
        ++stats.pixels_occluded;
        continue;
      }
      const double area = std::abs(polygon_area(q, 4));
      bool clipped = false;
      const double f_card =
          area > 0 ? covered_fraction(q, 4, area, qb, card, sa, sb, &clipped)
                   : 0;
      if (f_card <= 0)
        continue;
      const float surface =
          shader.surface(q, area, qb, f_card, sa, sb, &clipped);
      stats.pixels_clipped += clipped;
      row[i] = float(row[i] * (1 - f_card) + surface * f_card);
      if (f_card >= 1)
        zrow[i] = std::min(zrow[i], z);
    }
  }
}

} // namespace poscom
