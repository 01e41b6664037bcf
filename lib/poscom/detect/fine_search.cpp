#include "poscom/detect/fine_search.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace poscom {
namespace {

// One profile across the edge at scan position b, before level smoothing.
struct Profile {
  int b = 0, c = 0, half = 0; // window centre and half width (integration)
  float sum = 0;              // sum of values over [c - half, c + half]
  float left = 0, right = 0;  // levels beyond the window
  double a = 0;               // edge position along the axis
};

double edge_position(const Profile &p, float left, float right) {
  const float n = static_cast<float>(2 * p.half + 1);
  const double u = (p.sum - n * left) / (right - left);
  return p.c + p.half + 0.5 - u;
}

bool measure(const LinearImage &img, int axis, double a_pred, int b,
             double slope, const DetectorOptions &o, Profile &p) {
  p.b = b;
  p.c = static_cast<int>(std::lround(a_pred));
  p.half = static_cast<int>(
      std::ceil(o.edge_halfwidth_px * std::sqrt(1 + slope * slope)));
  const int reach = p.half + 2;
  if (b < 0 || b >= img.size_b(axis) || p.c - reach < 0 ||
      p.c + reach >= img.size_a(axis))
    return false;
  p.left = 0.5f * (img.at_ab(axis, p.c - reach, b) +
                   img.at_ab(axis, p.c - reach + 1, b));
  p.right = 0.5f * (img.at_ab(axis, p.c + reach, b) +
                    img.at_ab(axis, p.c + reach - 1, b));
  if (std::abs(p.right - p.left) < o.min_contrast ||
      std::max(p.left, p.right) >= o.saturation_level)
    return false;
  p.sum = 0;
  for (int k = -p.half; k <= p.half; ++k)
    p.sum += img.at_ab(axis, p.c + k, b);
  p.a = edge_position(p, p.left, p.right);
  return std::abs(p.a - p.c) <= p.half;
}

float ratio_of(float l, float r) { return std::min(l, r) / std::max(l, r); }

// Walk one way from the seed profile; appends accepted profiles in order.
void walk(const LinearImage &img, int axis, const Profile &seed, double slope,
          int dir, float ref_ratio, const DetectorOptions &o,
          std::vector<Profile> &out) {
  const bool rising = seed.right > seed.left;
  double a_last = seed.a;
  int b_last = seed.b, misses = 0;
  std::deque<std::pair<int, double>> recent{{seed.b, seed.a}};
  // Running side levels: a profile whose levels jump (a corner, another
  // edge in the window) ends the walk instead of bending the line.
  float ml = seed.left, mr = seed.right;
  for (int b = seed.b + dir;; b += dir) {
    const double a_pred = a_last + slope * (b - b_last);
    Profile p;
    const bool ok =
        measure(img, axis, a_pred, b, slope, o, p) &&
        (p.right > p.left) == rising &&
        std::abs(p.a - a_pred) <= o.trace_max_deviation_px &&
        std::abs(ratio_of(p.left, p.right) - ref_ratio) <=
            o.trace_ratio_tolerance &&
        std::abs(p.left - ml) <= o.trace_level_tolerance * std::max(ml, mr) &&
        std::abs(p.right - mr) <= o.trace_level_tolerance * std::max(ml, mr);
    if (!ok) {
      if (++misses > o.trace_max_gap || b < 0 || b >= img.size_b(axis))
        break;
      continue;
    }
    misses = 0;
    out.push_back(p);
    ml += 0.25f * (p.left - ml);
    mr += 0.25f * (p.right - mr);
    a_last = p.a;
    b_last = b;
    recent.emplace_back(b, p.a);
    if (recent.size() > 12)
      recent.pop_front();
    if (recent.size() >= 4) // slope from the recent chord: follows the edge
      slope = (recent.back().second - recent.front().second) /
              (recent.back().first - recent.front().first);
    if (std::abs(slope) > 1.2) // the edge turned past 45 deg: other axis
      break;
  }
}

// Median of a sliding window kept sorted (windows are ~41 values).
class SlidingMedian {
public:
  void insert(float x) {
    v_.insert(std::upper_bound(v_.begin(), v_.end(), x), x);
  }
  void erase(float x) { v_.erase(std::lower_bound(v_.begin(), v_.end(), x)); }
  float median() const { return v_[v_.size() / 2]; }

private:
  std::vector<float> v_;
};

// Side levels averaged over neighbouring profiles (they vary slowly along an
// edge), then the sub-pixel position from the smoothed levels: less noise.
void build_segment_points(const std::vector<Profile> &prof, int axis,
                          const DetectorOptions &o, EdgeSegment &seg) {
  const int n = static_cast<int>(prof.size()), m = o.level_smoothing_points;
  seg.points.reserve(n);
  // Median, not mean: profiles near a corner or a shadow boundary see
  // other levels and must not leak into their neighbours. Sliding sorted
  // windows: one insert and one erase per point instead of a selection.
  SlidingMedian ls, rs;
  for (int j = 0; j <= std::min(n - 1, m); ++j) {
    ls.insert(prof[j].left);
    rs.insert(prof[j].right);
  }
  for (int i = 0; i < n; ++i) {
    if (i - m - 1 >= 0) {
      ls.erase(prof[i - m - 1].left);
      rs.erase(prof[i - m - 1].right);
    }
    if (i > 0 && i + m < n) {
      ls.insert(prof[i + m].left);
      rs.insert(prof[i + m].right);
    }
    const float l = ls.median(), r = rs.median();
    const double a = edge_position(prof[i], l, r);
    EdgePoint e;
    e.px = axis == 0 ? Eigen::Vector2d(a, prof[i].b)
                     : Eigen::Vector2d(prof[i].b, a);
    e.fit = e.px;
    if (o.camera) {
      const auto xn = o.camera->pixel_to_normalized(e.px);
      if (!xn)
        continue;
      e.fit = o.camera->normalized_to_ideal_pixel(*xn);
    }
    e.ratio = ratio_of(prof[i].left, prof[i].right);
    e.dark = std::min(l, r);
    e.bright = std::max(l, r);
    e.window_half_px = static_cast<float>(prof[i].half + 2);
    seg.points.push_back(e);
  }
  seg.rising = n > 0 && prof[0].right > prof[0].left;
}

} // namespace

std::optional<EdgeSegment> trace_edge(const LinearImage &img,
                                      const EdgeSeed &seed,
                                      const DetectorOptions &o,
                                      TraceMask &mask) {
  const int x = seed.x, y = seed.y;
  if (!img.inside(x, y, 1))
    return std::nullopt;
  auto v = [&](int dx, int dy) { return img.at(x + dx, y + dy); };
  const double gx = (v(1, -1) + 2 * v(1, 0) + v(1, 1)) -
                    (v(-1, -1) + 2 * v(-1, 0) + v(-1, 1));
  const double gy = (v(-1, 1) + 2 * v(0, 1) + v(1, 1)) -
                    (v(-1, -1) + 2 * v(0, -1) + v(1, -1));
  if (gx == 0 && gy == 0)
    return std::nullopt;
  const int axis = std::abs(gx) >= std::abs(gy) ? 0 : 1;
  const double ga = axis == 0 ? gx : gy, gb = axis == 0 ? gy : gx;
  const double slope = -gb / ga; // da/db along the edge
  Profile p0;
  const int a0 = axis == 0 ? x : y, b0 = axis == 0 ? y : x;
  if (!measure(img, axis, a0, b0, slope, o, p0))
    return std::nullopt;
  const float ref = ratio_of(p0.left, p0.right);
  std::vector<Profile> back, fwd;
  walk(img, axis, p0, slope, -1, ref, o, back);
  walk(img, axis, p0, slope, +1, ref, o, fwd);
  std::vector<Profile> prof(back.rbegin(), back.rend());
  prof.push_back(p0);
  prof.insert(prof.end(), fwd.begin(), fwd.end());
  if (static_cast<int>(prof.size()) < o.min_segment_points)
    return std::nullopt;
  EdgeSegment seg;
  seg.axis = axis;
  build_segment_points(prof, axis, o, seg);
  for (const EdgePoint &e : seg.points)
    mask.mark(static_cast<int>(e.px.x()), static_cast<int>(e.px.y()));
  if (!finish_segment(o, seg))
    return std::nullopt;
  return seg;
}

} // namespace poscom

namespace poscom {

bool finish_segment(const DetectorOptions &o, EdgeSegment &seg) {
  if (static_cast<int>(seg.points.size()) < o.min_segment_points)
    return false;
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(seg.points.size());
  for (const EdgePoint &e : seg.points)
    pts.push_back(e.fit);
  std::vector<char> inlier;
  const auto line = fit_line_robust(pts, {}, &inlier);
  if (!line || line->inliers < o.min_segment_points)
    return false;
  seg.line = *line;
  // Orient the normal from dark to bright: bright lies at +a when rising.
  const Eigen::Vector2d e_a =
      seg.axis == 0 ? Eigen::Vector2d::UnitX() : Eigen::Vector2d::UnitY();
  if ((seg.line.normal.dot(e_a) > 0) != seg.rising) {
    seg.line.normal = -seg.line.normal;
    seg.line.dir = -seg.line.dir;
  }
  std::vector<float> ratios;
  seg.t_min = 1e300;
  seg.t_max = -1e300;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!inlier[i])
      continue;
    ratios.push_back(seg.points[i].ratio);
    const double t = seg.line.along(pts[i]);
    seg.t_min = std::min(seg.t_min, t);
    seg.t_max = std::max(seg.t_max, t);
  }
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2,
                   ratios.end());
  seg.ratio = ratios[ratios.size() / 2];
  return true;
}

} // namespace poscom
