#include "poscom/detect/target_graph.h"

#include "poscom/detect/homography.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

namespace poscom {
namespace {

constexpr double kPi = 3.14159265358979323846;
// How far apart (px) two sides of one stripe may be: kReachPerLength times
// the longer side plus kReachSlackPx.
constexpr double kReachPerLength = 6.0;
constexpr double kReachSlackPx = 15.0;
// A stripe's hypotheses take its perspective (a homography of its corners
// instead of an affine map) when its shortest side is at least
// kPerspectiveStripePx and that moves the other stripe by more than
// kPerspectiveApartPx.
constexpr double kPerspectiveStripePx = 24.0;
constexpr double kPerspectiveApartPx = 1.0;
// Side pairs farther apart than kNearSpanPx (in x) are sought only among
// segments at least kLongSidePx long: a stripe whose sides are that far
// apart is at least 80 px wide, and even foreshortened and partly traced
// its sides are longer than this.
constexpr double kNearSpanPx = 160.0;
constexpr double kLongSidePx = 60.0;

struct SegmentPair {
  int a = 0, b = 0;
};

// Dark between a and b: each lies on the other's dark side (normals point
// dark -> bright, so outward of the stripe).
bool is_stripe_pair(const EdgeSegment &a, const EdgeSegment &b,
                    const DetectorOptions &o, double cos_parallel) {
  if (a.line.normal.dot(b.line.normal) > -cos_parallel)
    return false;
  if (std::abs(a.ratio - b.ratio) > o.trace_ratio_tolerance)
    return false;
  const double da = a.line.distance(b.centre()),
               db = b.line.distance(a.centre());
  if (da > -o.min_stripe_width_px || db > -o.min_stripe_width_px)
    return false;
  // Under tilt a stripe is a parallelogram: opposite sides need not
  // overlap, but they are not far apart compared with their lengths. The
  // short sides of a stripe (L = 2 w) tilted by 60 deg are a quarter of its
  // length apart, and traced a few pixels short of the corners.
  const double reach =
      kReachPerLength * std::max(a.length(), b.length()) + kReachSlackPx;
  if (-da > reach)
    return false;
  const double shift =
      std::abs(a.line.along(b.centre()) - 0.5 * (a.t_min + a.t_max));
  return shift < -da + reach;
}

// Segment s must lie on its quad side (corners p, q) within slack.
bool within_side(const EdgeSegment &s, const Eigen::Vector2d &p,
                 const Eigen::Vector2d &q, double slack) {
  const double tp = s.line.along(p), tq = s.line.along(q);
  const double lo = std::min(tp, tq), hi = std::max(tp, tq);
  return s.t_min >= lo - slack && s.t_max <= hi + slack &&
         s.length() >= 0.15 * (hi - lo);
}

bool make_quad(const std::vector<EdgeSegment> &segs, const SegmentPair &P,
               const SegmentPair &Q, const DetectorOptions &o,
               StripeCandidate &out) {
  const EdgeSegment &a = segs[P.a], &b = segs[P.b], &c = segs[Q.a],
                    &d = segs[Q.b];
  const auto ac = intersect(a.line, c.line), bc = intersect(b.line, c.line),
             bd = intersect(b.line, d.line), ad = intersect(a.line, d.line);
  if (!ac || !bc || !bd || !ad)
    return false;
  const double slack = 3.0;
  if (!within_side(a, *ac, *ad, slack) || !within_side(b, *bc, *bd, slack) ||
      !within_side(c, *ac, *bc, slack) || !within_side(d, *ad, *bd, slack))
    return false;
  std::vector<Eigen::Vector2d> poly = {*ac, *bc, *bd, *ad};
  const double area = signed_area(poly);
  if (std::abs(area) < o.min_stripe_width_px * o.min_stripe_width_px)
    return false;
  if (area > 0)
    std::reverse(poly.begin(), poly.end());
  const float rmin = std::min({a.ratio, b.ratio, c.ratio, d.ratio});
  const float rmax = std::max({a.ratio, b.ratio, c.ratio, d.ratio});
  if (rmax - rmin > o.trace_ratio_tolerance)
    return false;
  out.segments = {P.a, P.b, Q.a, Q.b};
  std::copy(poly.begin(), poly.end(), out.corners.begin());
  // Median-ish ratio of the four sides, weighted by nothing: robust enough
  // to choose a geometry; identification uses all edge points later.
  std::array<float, 4> r = {a.ratio, b.ratio, c.ratio, d.ratio};
  std::sort(r.begin(), r.end());
  out.ratio = 0.5f * (r[1] + r[2]);
  out.points = static_cast<int>(a.points.size() + b.points.size() +
                                c.points.size() + d.points.size());
  return true;
}

constexpr double kPairEndShortfallPx = 3;

bool pair_quad(const std::vector<EdgeSegment> &segs, const SegmentPair &P,
               const DetectorOptions &o, StripeCandidate &out) {
  const EdgeSegment &a = segs[P.a], &b = segs[P.b];
  // Only long sides: at least as long as the stripe is wide.
  const double width = -a.line.distance(b.centre());
  if (a.length() < 0.8 * width || b.length() < 0.8 * width)
    return false;
  // The traces stop where their profile window meets the short side's
  // blur, short of the corner (4-5 px on stripes 8-9 px wide): the ends
  // move out by part of that, so the short sides lie within the first
  // refit's 3 px.
  const double ext = std::min(kPairEndShortfallPx, 0.3 * width);
  const Eigen::Vector2d a0 = a.line.point + (a.t_min - ext) * a.line.dir,
                        a1 = a.line.point + (a.t_max + ext) * a.line.dir;
  Eigen::Vector2d b0 = b.line.point + (b.t_min - ext) * b.line.dir,
                  b1 = b.line.point + (b.t_max + ext) * b.line.dir;
  if ((b0 - a0).squaredNorm() + (b1 - a1).squaredNorm() >
      (b1 - a0).squaredNorm() + (b0 - a1).squaredNorm())
    std::swap(b0, b1);
  std::vector<Eigen::Vector2d> poly = {a0, a1, b1, b0};
  const double area = signed_area(poly);
  if (std::abs(area) < o.min_stripe_width_px * o.min_stripe_width_px)
    return false;
  if (area > 0)
    std::reverse(poly.begin(), poly.end());
  out.segments = {P.a, P.b, P.a, P.b};
  std::copy(poly.begin(), poly.end(), out.corners.begin());
  out.ratio = 0.5f * (a.ratio + b.ratio);
  out.points = static_cast<int>(a.points.size() + b.points.size());
  return true;
}

bool same_quad(const StripeCandidate &x, const StripeCandidate &y) {
  // Corners may start at different indices: compare as sets.
  for (const auto &p : x.corners) {
    double best = 1e300;
    for (const auto &q : y.corners)
      best = std::min(best, (p - q).squaredNorm());
    if (best > 4.0)
      return false;
  }
  return true;
}

// Duplicates have corners within 2 px, so centres within a few px: look
// them up in an 8 px grid of centres instead of comparing all pairs.
std::vector<StripeCandidate>
unique_quads(const std::vector<StripeCandidate> &all) {
  std::unordered_map<unsigned long long, std::vector<int>> grid;
  // Clamped before the cast: corners far outside the image (nearly
  // parallel sides) must not overflow the conversion.
  auto to_cell = [](double v) {
    if (!std::isfinite(v))
      return 0LL;
    return static_cast<long long>(std::floor(std::clamp(v / 8, -1e9, 1e9)));
  };
  auto cell = [&](const StripeCandidate &c) {
    const Eigen::Vector2d m =
        0.25 * (c.corners[0] + c.corners[1] + c.corners[2] + c.corners[3]);
    return std::make_pair(to_cell(m.x()), to_cell(m.y()));
  };
  // Unsigned: a left shift of a negative cell index is undefined (UBSan).
  auto key = [](long long x, long long y) {
    return (static_cast<unsigned long long>(x) << 32) ^
           (static_cast<unsigned long long>(y) & 0xffffffffULL);
  };
  std::vector<StripeCandidate> unique;
  for (const auto &c : all) {
    const auto [cx, cy] = cell(c);
    bool dup = false;
    for (long long dy = -1; dy <= 1 && !dup; ++dy)
      for (long long dx = -1; dx <= 1 && !dup; ++dx) {
        const auto it = grid.find(key(cx + dx, cy + dy));
        if (it != grid.end())
          for (int u : it->second)
            dup = dup || same_quad(c, unique[u]);
      }
    if (dup)
      continue;
    grid[key(cx, cy)].push_back(static_cast<int>(unique.size()));
    unique.push_back(c);
  }
  return unique;
}

// What the side-pair loop tests first, in centre-x order.
struct SegmentKey {
  Eigen::Vector2d centre, normal;
  double length;
  float ratio;
  int index;
};

std::vector<SegmentKey> sorted_keys(const std::vector<EdgeSegment> &segs) {
  std::vector<SegmentKey> key(segs.size());
  for (size_t i = 0; i < segs.size(); ++i)
    key[i] = {segs[i].centre(), segs[i].line.normal, segs[i].length(),
              segs[i].ratio, static_cast<int>(i)};
  // std::sort as before this table existed: the same order of ties.
  std::sort(key.begin(), key.end(), [](const auto &x, const auto &y) {
    return x.centre.x() < y.centre.x();
  });
  return key;
}

// What the pair-of-pairs loop tests first, in pair-centre-x order.
struct PairKey {
  Eigen::Vector2d centre_a, centre_b, dir_a;
  double x; // centre x of the pair
  SegmentPair pair;
};

std::vector<PairKey> sorted_pair_keys(const std::vector<EdgeSegment> &segs,
                                      const std::vector<SegmentPair> &pairs) {
  std::vector<PairKey> key(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector2d ca = segs[pairs[i].a].centre(),
                          cb = segs[pairs[i].b].centre();
    key[i] = {ca, cb, segs[pairs[i].a].line.dir, 0.5 * (ca.x() + cb.x()),
              pairs[i]};
  }
  std::sort(key.begin(), key.end(),
            [](const auto &x, const auto &y) { return x.x < y.x; });
  return key;
}

} // namespace

std::vector<StripeCandidate>
find_stripe_candidates(const std::vector<EdgeSegment> &segs,
                       const DetectorOptions &o, double max_span_px,
                       bool *truncated) {
  long budget = o.max_graph_tests;
  if (truncated)
    *truncated = false;
  auto spend = [&] {
    if (--budget >= 0)
      return true;
    if (truncated)
      *truncated = true;
    return false;
  };
  const double cos_parallel = std::cos(o.max_parallel_deg * kPi / 180);
  // Stripe sides meet at >= ~30 deg even at 60 deg tilt.
  const double cos_crossing = std::cos(30.0 * kPi / 180);
  // Segments sorted by centre x: a stripe's sides are near each other, so
  // each segment is only compared with its neighbours (no O(n^2) on busy
  // photographs). The loops read compact copies of what their cheap tests
  // need: on a photograph they make ~0.5 M tests each, and reading the
  // segments themselves missed the cache.
  const std::vector<SegmentKey> key = sorted_keys(segs);
  std::vector<SegmentPair> pairs;
  // Pairs of keys whose centres are (dx_lo, dx_hi] apart in x.
  auto add_pairs = [&](const std::vector<SegmentKey> &keys, double dx_lo,
                       double dx_hi) {
    for (size_t oi = 0; oi < keys.size() && budget >= 0; ++oi) {
      const SegmentKey &ka = keys[oi];
      const double reach =
          std::min(dx_hi, kReachPerLength * ka.length + kReachSlackPx);
      for (size_t oj = oi + 1; oj < keys.size() && spend(); ++oj) {
        const SegmentKey &kb = keys[oj];
        const double dx = kb.centre.x() - ka.centre.x();
        if (dx > dx_hi)
          break;
        // Cheapest tests first: opposite normals, similar ratio.
        if (dx <= dx_lo || ka.normal.dot(kb.normal) > -cos_parallel ||
            std::abs(ka.ratio - kb.ratio) > o.trace_ratio_tolerance)
          continue;
        const double reach_ab = reach + kReachPerLength * kb.length;
        if ((kb.centre - ka.centre).squaredNorm() > reach_ab * reach_ab)
          continue;
        if (is_stripe_pair(segs[ka.index], segs[kb.index], o, cos_parallel))
          pairs.push_back(
              {std::min(ka.index, kb.index), std::max(ka.index, kb.index)});
      }
    }
  };
  // Every segment against its neighbours up to kNearSpanPx away; only the
  // long ones, which a stripe that large has, against the long ones
  // farther out. The near pass alone with the whole span made the graph
  // 9x slower on photographs.
  const double near_span = std::min(max_span_px, kNearSpanPx);
  add_pairs(key, -1, near_span);
  if (max_span_px > near_span) {
    std::vector<SegmentKey> long_keys;
    for (const SegmentKey &k : key)
      if (k.length >= kLongSidePx)
        long_keys.push_back(k);
    add_pairs(long_keys, near_span, max_span_px);
  }
  const std::vector<PairKey> pkey = sorted_pair_keys(segs, pairs);
  std::vector<StripeCandidate> out;
  budget = o.max_graph_tests; // the same again for the pairs of pairs
  for (size_t p = 0; p < pkey.size() && budget >= 0; ++p) {
    const PairKey &P = pkey[p];
    const Eigen::Vector2d cp = 0.5 * (P.centre_a + P.centre_b);
    // The short sides' centres lie within half a stripe length of the
    // stripe centre: the span never needs to exceed max_stripe_span_px
    // (long photo edges would otherwise pair with everything around).
    // Beyond kNearSpanPx only for a pair of long sides as far apart as a
    // stripe that large has (its other sides' centres then lie within half
    // its length, which is at most its sides' distance).
    const double apart = (P.centre_a - P.centre_b).norm();
    const double len_a = segs[P.pair.a].length(),
                 len_b = segs[P.pair.b].length();
    const bool large =
        apart > kNearSpanPx && len_a >= kLongSidePx && len_b >= kLongSidePx;
    const double span =
        std::min(large ? max_span_px : kNearSpanPx, apart + len_a + len_b);
    const double span2 = span * span;
    for (size_t q = p + 1; q < pkey.size() && spend(); ++q) {
      const PairKey &Q = pkey[q];
      if (Q.x - cp.x() > span)
        break;
      // The other pair of sides of the same stripe is close by.
      if ((Q.centre_a - cp).squaredNorm() > span2 ||
          (Q.centre_b - cp).squaredNorm() > span2)
        continue;
      if (Q.pair.a == P.pair.a || Q.pair.a == P.pair.b ||
          Q.pair.b == P.pair.a || Q.pair.b == P.pair.b)
        continue;
      if (std::abs(P.dir_a.dot(Q.dir_a)) > cos_crossing)
        continue;
      StripeCandidate c;
      if (make_quad(segs, P.pair, Q.pair, o, c))
        out.push_back(c);
    }
  }
  // Pairs of segments that bound one quadrilateral together.
  std::vector<std::pair<int, int>> in_quad;
  for (const auto &c : out)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        in_quad.emplace_back(std::min(c.segments[i], c.segments[j]),
                             std::max(c.segments[i], c.segments[j]));
  std::sort(in_quad.begin(), in_quad.end());
  std::stable_sort(out.begin(), out.end(), [](const auto &x, const auto &y) {
    return x.points > y.points;
  });
  // Small or strongly tilted stripes may lack short sides long enough to
  // trace: a pair of long sides alone, closed at its segment ends, still
  // predicts the target well enough for the refit to take over. Every pair
  // no quadrilateral already has: a side may also bound a false one (the
  // outer sides of both stripes closed by two of their ends, when the
  // others went untraced: a low-contrast target lost). On the photographs
  // 353 hypotheses per frame against 326 when a side in any quadrilateral
  // was left out, 83 past the quick check against 79.
  for (const PairKey &P : pkey)
    if (!std::binary_search(in_quad.begin(), in_quad.end(),
                            std::make_pair(std::min(P.pair.a, P.pair.b),
                                           std::max(P.pair.a, P.pair.b)))) {
      StripeCandidate c;
      if (pair_quad(segs, P.pair, o, c))
        out.push_back(c);
    }
  return unique_quads(out);
}

double stripe_span_limit(const DetectorOptions &o, int width, int height) {
  if (o.max_stripe_span_px > 0)
    return o.max_stripe_span_px;
  return std::max(160.0, 0.45 * std::max(width, height));
}

std::vector<TargetHypothesis>
stripe_hypotheses(const StripeCandidate &stripe, int index,
                  const TargetGeometry &geometry) {
  const auto v = geometry.vertices_2d_mm();
  const std::vector<Eigen::Vector2d> model = {v[0], v[1], v[2], v[3]};
  // Under perspective (strong tilt, or 17 deg of yaw at 600 mm with
  // stripes 85 px wide) the affine map of one stripe's corners puts the
  // other stripe's far side 3-5 px off, beyond the first refit's reach;
  // the homography of the corners carries the perspective. A small stripe's
  // corners are too rough for that (the homography extrapolates them
  // badly), and its perspective over the target is small anyway.
  const auto &c = stripe.corners;
  const double side = std::min({(c[1] - c[0]).norm(), (c[2] - c[1]).norm(),
                                (c[3] - c[2]).norm(), (c[0] - c[3]).norm()});
  // One homography of the corners serves all four labellings: labelling k
  // is it after the model's own map of corner i onto corner i + k (affine,
  // the stripe being a rectangle), which costs less than three more DLTs.
  std::optional<Eigen::Matrix3d> P0;
  if (side >= kPerspectiveStripePx)
    P0 = fit_homography(model, {c.begin(), c.end()});
  std::vector<TargetHypothesis> out;
  for (int k = 0; k < 4; ++k) {
    std::vector<Eigen::Vector2d> img(4), turned(4);
    for (int i = 0; i < 4; ++i) {
      img[i] = c[(k + i) % 4];
      turned[i] = model[(k + i) % 4];
    }
    auto H = fit_affine(model, img);
    if (!H)
      continue;
    if (P0)
      if (const auto R = fit_affine(model, turned)) {
        const Eigen::Matrix3d P = *P0 * *R;
        double apart = 0;
        for (int i = 4; i < 8; ++i)
          apart = std::max(
              apart,
              (apply_homography(P, v[i]) - apply_homography(*H, v[i])).norm());
        if (apart > kPerspectiveApartPx && std::isfinite(apart))
          H = P;
      }
    TargetHypothesis h;
    h.H = *H;
    h.ratio = stripe.ratio;
    h.stripe = index;
    out.push_back(h);
  }
  return out;
}

} // namespace poscom
