#include "poscom/detect/fine_search.h"

#include "poscom/detect/order_statistic.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace poscom {
namespace {

// One profile across the edge at scan position b, before level smoothing.
struct Profile {
  int b = 0, c = 0, half = 0; // window centre and half width (integration)
  int reach = 0;              // distance of the level samples from c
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
  p.c = static_cast<int>(std::floor(a_pred + 0.5)); // not lround: a libm call
  // Along the axis the transition is sqrt(1 + slope^2) wider than across.
  const double stretch = std::sqrt(1 + slope * slope);
  p.half = static_cast<int>(std::ceil(
      std::min(o.integration_halfwidth_px, o.edge_halfwidth_px) * stretch));
  p.reach = static_cast<int>(std::ceil(o.edge_halfwidth_px * stretch)) + 2;
  const int reach = p.reach;
  if (b < 0 || b >= img.size_b(axis) || p.c - reach < 0 ||
      p.c + reach >= img.size_a(axis))
    return false;
  const uchar *centre = img.ptr_ab(axis, p.c, b);
  const std::ptrdiff_t d = img.step_a(axis);
  auto value = [&](int k) { return img.at_ptr(centre + k * d); };
  p.left = 0.5f * (value(-reach) + value(-reach + 1));
  p.right = 0.5f * (value(reach) + value(reach - 1));
  if (std::abs(p.right - p.left) < o.min_contrast ||
      std::max(p.left, p.right) >= o.saturation_level)
    return false;
  p.sum = 0;
  for (int k = -p.half; k <= p.half; ++k)
    p.sum += value(k);
  p.a = edge_position(p, p.left, p.right);
  return std::abs(p.a - p.c) <= p.half;
}

float ratio_of(float l, float r) { return std::min(l, r) / std::max(l, r); }

// Raw and fit positions of the edge at a along the axis on scan line b;
// false when the intrinsics cannot undistort it.
bool place_edge_point(const DetectorOptions &o, int axis, double a, int b,
                      EdgePoint &e) {
  e.px = axis == 0 ? Eigen::Vector2d(a, b) : Eigen::Vector2d(b, a);
  e.fit = e.px;
  if (!o.camera) {
    if (!o.lens)
      return true;
    const auto fit = o.lens->raw_to_fit(e.px);
    if (fit)
      e.fit = *fit;
    return fit.has_value();
  }
  const auto xn = o.camera->pixel_to_normalized(e.px);
  if (!xn)
    return false;
  e.fit = o.camera->normalized_to_ideal_pixel(*xn);
  return true;
}

// Walk one way from the seed profile; appends accepted profiles in order.
void walk(const LinearImage &img, int axis, const Profile &seed, double slope,
          int dir, float ref_ratio, const DetectorOptions &o,
          std::vector<Profile> &out) {
  const bool rising = seed.right > seed.left;
  double a_last = seed.a;
  int b_last = seed.b, misses = 0;
  // The last kRecent accepted (b, a) positions, as a ring.
  constexpr int kRecent = 12;
  std::array<std::pair<int, double>, kRecent> recent;
  int n_recent = 1, head = 0; // head: index of the oldest entry
  recent[0] = {seed.b, seed.a};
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
    if (n_recent < kRecent) {
      recent[n_recent++] = {b, p.a};
    } else {
      recent[head] = {b, p.a};
      head = (head + 1) % kRecent;
    }
    const auto &oldest = recent[head];
    const auto &newest = recent[(head + n_recent - 1) % kRecent];
    if (n_recent >= 4) // slope from the recent chord: follows the edge
      slope = (newest.second - oldest.second) / (newest.first - oldest.first);
    if (std::abs(slope) > 1.2) // the edge turned past 45 deg: other axis
      break;
  }
}

// Median of the left (or right) levels of profiles [lo, hi].
float window_median(const std::vector<Profile> &prof, int lo, int hi,
                    bool right, std::vector<float> &scratch) {
  scratch.clear();
  for (int j = lo; j <= hi; ++j)
    scratch.push_back(right ? prof[j].right : prof[j].left);
  const int n = static_cast<int>(scratch.size());
  return kth_smallest(scratch.data(), n, n / 2);
}

// Spacing of the profiles at which the window medians are taken; levels in
// between are interpolated. Levels vary over tens of profiles (lighting,
// shadow boundaries are handled by the median), so this loses nothing and
// costs an eighth of a median per point.
constexpr int kLevelKnotSpacing = 8;

// Side levels averaged over neighbouring profiles (they vary slowly along an
// edge), then the sub-pixel position from the smoothed levels: less noise.
void build_segment_points(const std::vector<Profile> &prof, int axis,
                          const DetectorOptions &o, EdgeSegment &seg) {
  const int n = static_cast<int>(prof.size()), m = o.level_smoothing_points;
  seg.points.reserve(n);
  // Median, not mean: profiles near a corner or a shadow boundary see
  // other levels and must not leak into their neighbours.
  std::vector<int> knots;
  for (int i = 0; i < n - 1; i += kLevelKnotSpacing)
    knots.push_back(i);
  knots.push_back(n - 1);
  std::vector<float> kl(knots.size()), kr(knots.size()), scratch;
  for (size_t k = 0; k < knots.size(); ++k) {
    const int lo = std::max(0, knots[k] - m),
              hi = std::min(n - 1, knots[k] + m);
    kl[k] = window_median(prof, lo, hi, false, scratch);
    kr[k] = window_median(prof, lo, hi, true, scratch);
  }
  for (int i = 0; i < n; ++i) {
    const size_t k = std::min(knots.size() - 1, size_t(i / kLevelKnotSpacing));
    const size_t k1 = std::min(knots.size() - 1, k + 1);
    const float w =
        k1 == k ? 0.f : float(i - knots[k]) / float(knots[k1] - knots[k]);
    const float l = kl[k] + w * (kl[k1] - kl[k]);
    const float r = kr[k] + w * (kr[k1] - kr[k]);
    const double a = edge_position(prof[i], l, r);
    EdgePoint e;
    if (!place_edge_point(o, axis, a, prof[i].b, e))
      continue;
    e.ratio = ratio_of(prof[i].left, prof[i].right);
    e.dark = std::min(l, r);
    e.bright = std::max(l, r);
    e.window_half_px = static_cast<float>(prof[i].reach);
    seg.points.push_back(e);
  }
  seg.rising = n > 0 && prof[0].right > prof[0].left;
}

// Straightness test of a traced chain: 1.5 px covers noise and blur at
// corners of the gap; 1 % of the chord covers lens curvature of long
// edges when no intrinsics are given.
constexpr double kStraightTolerancePx = 1.5;
constexpr double kStraightRelative = 0.01;
constexpr int kCornerSkipPoints = 2;

void split_runs(const std::vector<Eigen::Vector2d> &pts, int first, int last,
                double tol, double rel, int skip,
                std::vector<std::pair<int, int>> &runs) {
  const Eigen::Vector2d a = pts[first], d = pts[last] - a;
  const double len = d.norm();
  int worst = -1;
  double worst_dist = 0;
  if (len > 0)
    for (int i = first + 1; i < last; ++i) {
      const Eigen::Vector2d q = pts[i] - a;
      const double dist = std::abs(d.x() * q.y() - d.y() * q.x()) / len;
      if (dist > worst_dist) {
        worst_dist = dist;
        worst = i;
      }
    }
  if (worst < 0 || worst_dist <= tol + rel * len) {
    runs.emplace_back(first, last);
    return;
  }
  if (worst - skip - 1 > first)
    split_runs(pts, first, worst - skip - 1, tol, rel, skip, runs);
  if (worst + skip + 1 < last)
    split_runs(pts, worst + skip + 1, last, tol, rel, skip, runs);
}

} // namespace

std::vector<std::pair<int, int>>
straight_runs(const std::vector<Eigen::Vector2d> &pts, double tolerance_px,
              double relative, int corner_skip) {
  std::vector<std::pair<int, int>> runs;
  if (pts.size() >= 2)
    split_runs(pts, 0, static_cast<int>(pts.size()) - 1, tolerance_px, relative,
               corner_skip, runs);
  return runs;
}

int trace_edge(const LinearImage &img, const EdgeSeed &seed,
               const DetectorOptions &o, TraceMask &mask,
               std::vector<EdgeSegment> &out) {
  thread_local std::vector<Eigen::Vector2i> traced;
  traced.clear();
  const int added = trace_edge(img, seed, o, traced, out);
  for (const Eigen::Vector2i &p : traced)
    mask.mark(p.x(), p.y());
  return added;
}

int trace_edge(const LinearImage &img, const EdgeSeed &seed,
               const DetectorOptions &o, std::vector<Eigen::Vector2i> &traced,
               std::vector<EdgeSegment> &out) {
  const int x = seed.x, y = seed.y;
  if (!img.inside(x, y, 1))
    return 0;
  auto v = [&](int dx, int dy) { return img.at(x + dx, y + dy); };
  const double gx = (v(1, -1) + 2 * v(1, 0) + v(1, 1)) -
                    (v(-1, -1) + 2 * v(-1, 0) + v(-1, 1));
  const double gy = (v(-1, 1) + 2 * v(0, 1) + v(1, 1)) -
                    (v(-1, -1) + 2 * v(0, -1) + v(1, -1));
  if (gx == 0 && gy == 0)
    return 0;
  const int axis = std::abs(gx) >= std::abs(gy) ? 0 : 1;
  const double ga = axis == 0 ? gx : gy, gb = axis == 0 ? gy : gx;
  const double slope = -gb / ga; // da/db along the edge
  Profile p0;
  const int a0 = axis == 0 ? x : y, b0 = axis == 0 ? y : x;
  if (!measure(img, axis, a0, b0, slope, o, p0))
    return 0;
  const float ref = ratio_of(p0.left, p0.right);
  // Reused between traces (most fail after a few steps on photographs, and
  // the allocations cost more than the steps). thread_local: detect() is
  // const and may run on several threads.
  thread_local std::vector<Profile> back, fwd, prof;
  back.clear();
  fwd.clear();
  walk(img, axis, p0, slope, -1, ref, o, back);
  walk(img, axis, p0, slope, +1, ref, o, fwd);
  prof.assign(back.rbegin(), back.rend());
  prof.push_back(p0);
  prof.insert(prof.end(), fwd.begin(), fwd.end());
  if (static_cast<int>(prof.size()) < o.min_segment_points)
    return 0;
  EdgeSegment whole;
  whole.axis = axis;
  build_segment_points(prof, axis, o, whole);
  for (const EdgePoint &e : whole.points)
    traced.emplace_back(static_cast<int>(e.px.x()), static_cast<int>(e.px.y()));
  // Under strong tilt a stripe corner turns by 30-40 deg only, and the walk
  // follows it onto the short side; one line through both bends the
  // stripe. Split the chain where it is not straight.
  std::vector<Eigen::Vector2d> fit_pts;
  fit_pts.reserve(whole.points.size());
  for (const EdgePoint &e : whole.points)
    fit_pts.push_back(e.fit);
  int added = 0;
  for (const auto &[first, last] :
       straight_runs(fit_pts, kStraightTolerancePx, kStraightRelative,
                     kCornerSkipPoints)) {
    EdgeSegment seg;
    seg.axis = axis;
    seg.rising = whole.rising;
    seg.points.assign(whole.points.begin() + first,
                      whole.points.begin() + last + 1);
    if (finish_segment(o, seg)) {
      out.push_back(std::move(seg));
      ++added;
    }
  }
  return added;
}

bool measure_edge_point(const LinearImage &img, int axis, double a_pred, int b,
                        double slope, const DetectorOptions &o, EdgePoint &e,
                        bool &rising) {
  Profile p;
  if (!measure(img, axis, a_pred, b, slope, o, p))
    return false;
  if (!place_edge_point(o, axis, p.a, b, e))
    return false;
  e.dark = std::min(p.left, p.right);
  e.bright = std::max(p.left, p.right);
  e.ratio = ratio_of(p.left, p.right);
  e.window_half_px = static_cast<float>(p.reach);
  rising = p.right > p.left;
  return true;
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
  const int n_ratios = static_cast<int>(ratios.size());
  seg.ratio = kth_smallest(ratios.data(), n_ratios, n_ratios / 2);
  return true;
}

namespace {

// One seed's trace, made ahead of the mask.
struct SeedTrace {
  bool traced = false;
  std::vector<Eigen::Vector2i> marks;
  std::vector<EdgeSegment> segments;
};

// Each band of rows traces its own seeds in order with a mask of its own:
// a superset, nearly, of what the frame's mask lets through there (an edge
// that crosses into another band is traced in both; a seed that only the
// other band's trace would hide is traced here too). Empty when the pool
// would not share the bands out.
std::vector<SeedTrace> trace_ahead(const LinearImage &img,
                                   const std::vector<EdgeSeed> &seeds,
                                   const DetectorOptions &o,
                                   const WorkerPool &pool) {
  const int bands = 2 * pool.threads();
  // Each band's traces by seed index; nothing frame-sized is made until
  // the pool takes the job (inside a tracker region it declines).
  std::vector<std::vector<std::pair<int, SeedTrace>>> traced(bands);
  const bool shared = pool.try_run(bands, [&](int b) {
    TraceMask mask(img.width, img.height);
    for (int i = 0; i < static_cast<int>(seeds.size()); ++i) {
      const EdgeSeed &s = seeds[i];
      if (std::min(bands - 1, s.y * bands / std::max(1, img.height)) != b ||
          mask.used(s.x, s.y))
        continue;
      SeedTrace t;
      t.traced = true;
      trace_edge(img, s, o, t.marks, t.segments);
      for (const Eigen::Vector2i &p : t.marks)
        mask.mark(p.x(), p.y());
      traced[b].emplace_back(i, std::move(t));
    }
  });
  std::vector<SeedTrace> ahead;
  if (!shared)
    return ahead;
  ahead.resize(seeds.size());
  for (auto &band : traced)
    for (auto &[i, t] : band)
      ahead[i] = std::move(t);
  return ahead;
}

} // namespace

std::vector<EdgeSegment>
fine_search_all(const LinearImage &img, const std::vector<EdgeSeed> &seeds,
                const DetectorOptions &o, double ratio_lo, double ratio_hi,
                const WorkerPool *pool, DetectorStats &st) {
  // Traces are a function of the image and the seed alone, so those made
  // ahead are taken as they are where the frame's mask reaches their seed,
  // and the few it lets through that no band traced are traced here.
  std::vector<SeedTrace> ahead;
  if (pool && pool->threads() > 1 && seeds.size() > 1)
    ahead = trace_ahead(img, seeds, o, *pool);
  TraceMask mask(img.width, img.height);
  std::vector<EdgeSegment> segs;
  for (size_t k = 0; k < seeds.size(); ++k) {
    const EdgeSeed &s = seeds[k];
    if (mask.used(s.x, s.y)) {
      ++st.seeds_already_traced;
      continue;
    }
    const size_t before = segs.size();
    if (!ahead.empty() && ahead[k].traced) {
      for (const Eigen::Vector2i &p : ahead[k].marks)
        mask.mark(p.x(), p.y());
      for (EdgeSegment &e : ahead[k].segments)
        segs.push_back(std::move(e));
    } else {
      trace_edge(img, s, o, mask, segs);
    }
    // The segment's ratio is sharp (median of its points): drop edges no
    // catalog target can have before the target graph sees them.
    size_t keep = before;
    for (size_t i = before; i < segs.size(); ++i)
      if (segs[i].ratio >= ratio_lo - 0.04 &&
          segs[i].ratio <= ratio_hi + 0.04) {
        st.edge_points += static_cast<int>(segs[i].points.size());
        if (keep != i)
          segs[keep] = std::move(segs[i]);
        ++keep;
      }
    segs.resize(keep);
  }
  st.segments = static_cast<int>(segs.size());
  return segs;
}

} // namespace poscom
