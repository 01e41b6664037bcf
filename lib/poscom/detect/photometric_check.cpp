#include "poscom/detect/photometric_check.h"

#include "poscom/detect/fit_coordinates.h"
#include "poscom/detect/homography.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace poscom {
namespace {

float sample(const LinearImage &img, const DetectorOptions &o,
             const Eigen::Matrix3d &H, double x, double y) {
  const Eigen::Vector2d p =
      fit_to_raw(o, apply_homography(H, Eigen::Vector2d(x, y)));
  if (!p.allFinite())
    return std::numeric_limits<float>::quiet_NaN();
  return img.bilinear(p.x(), p.y());
}

// The gap counts as shadowed when it is this much darker than a margin.
constexpr float kShadowedGap = 0.85f;

// The quick check's tolerance on a measured dark / bright ratio.
bool ratio_agrees(float measured, float ratio) {
  return std::abs(measured - ratio) <= 0.08f + 0.25f * ratio;
}

// Looser, for the sample pairs of the verification: a shadow boundary
// between the two samples halves or doubles their ratio; a dark sample
// where the card must be bright (ratio near 1) still fails.
float pair_ceiling(float ratio) {
  return std::min(0.95f, 2.1f * ratio + 0.05f);
}
bool pair_agrees(float dark, float bright, float ratio) {
  if (!(dark >= 0) || !(bright > 0))
    return false;
  const float r = dark / bright;
  return r >= 0.4f * ratio - 0.03f && r <= pair_ceiling(ratio);
}

// Shadows of a cell's thin objects leave 0.5 of the light, 0.25 where two
// cross: a sample at 0.2-0.75 of its lit level can be in one. A darker
// card sample is no such shadow (a chessboard's dark square).
constexpr float kShadowLow = 0.2f, kShadowHigh = 0.75f;

enum class CardPlace { kGap, kMargin, kGapEnd, kEnd, kDiagonal };

struct SamplePair {
  float dark = 0, bright = 0;
  CardPlace place = CardPlace::kGap; // where the card sample is
  bool beside = false; // in the gap, a margin, or in line with a shadowed gap
};

// A failed pair that one shadow explains: a boundary between its samples
// leaves the stripe lit and the card in shadow (the stripe reads up to 4x
// its ratio: on a pale target brighter than the card beside it), or the
// other way round; the sample in light agrees with the card's lit level.
// Only pairs beside the stripes are explained so, and beyond the gap's
// ends where a shadow lies along the whole gap: elsewhere beyond the
// stripes' ends a dark card is the chessboard the test is there to reject.
bool shadow_explains(const SamplePair &p, float ratio, float lit) {
  if (!p.beside || !(lit > 0) || !(p.bright > 0))
    return false;
  const float r = p.dark / p.bright;
  if (r > pair_ceiling(ratio)) // card in shadow
    return p.bright >= kShadowLow * lit && p.bright < kShadowHigh * lit &&
           ratio_agrees(p.dark / lit, ratio);
  const float f = r / ratio; // stripe in shadow: its share of the light
  return p.bright >= kShadowHigh * lit && f >= kShadowLow && f < kShadowHigh;
}

// A shadow along the whole gap reaches beyond its ends: the card samples
// there count as beside the stripes when they are as dark as the gap's
// (within 25 %), the gap is in shadow, and the card off the outer corners
// is as bright as it must be (on a chessboard it is a dark square).
void mark_gap_shadow(SamplePair *pairs, int n, float lit, float ratio) {
  std::array<float, 32> gap;
  int m = 0;
  for (int k = 0; k < n; ++k) {
    if (pairs[k].place == CardPlace::kGap)
      gap[m++] = pairs[k].bright;
    if (pairs[k].place == CardPlace::kDiagonal &&
        !pair_agrees(pairs[k].dark, pairs[k].bright, ratio))
      return;
  }
  if (m == 0)
    return;
  std::nth_element(gap.begin(), gap.begin() + m / 2, gap.begin() + m);
  const float level = gap[m / 2];
  if (!(level >= kShadowLow * lit && level < kShadowHigh * lit))
    return;
  for (int k = 0; k < n; ++k)
    if (pairs[k].place == CardPlace::kGapEnd &&
        std::abs(pairs[k].bright - level) <= 0.25f * level)
      pairs[k].beside = true;
}

} // namespace

// Pairs of (stripe, bright) samples at the same model height: local pairs
// keep the test valid under shadows and lighting gradients. Pairs a shadow
// explains (shadow_explains) say nothing and are left out, at most half of
// those beside the stripes (else none is: the stripes' sides must still be
// seen against the card); every other pair that disagrees counts against.
double photometric_agreement(const Eigen::Matrix3d &H, const TargetGeometry &g,
                             float ratio, const LinearImage &img,
                             const DetectorOptions &o) {
  const double w = g.stripe_width_mm, h = g.gap_mm / 2, L = g.stripe_length_mm;
  const double off = std::max(0.2 * w, std::min(g.margin_mm, w) / 2);
  const double xs0 = -h - w / 2, xs1 = h + w / 2;
  std::array<SamplePair, 32> pairs;
  int n = 0;
  auto pair = [&](double xd, double yd, double xb, double yb, CardPlace at) {
    const float d = sample(img, o, H, xd, yd), b = sample(img, o, H, xb, yb);
    if (!std::isnan(d) && !std::isnan(b))
      pairs[n++] = {d, b, at,
                    at == CardPlace::kGap || at == CardPlace::kMargin};
  };
  for (int j = 0; j < 5; ++j) {
    const double y = L * (-0.4 + 0.2 * j);
    pair(xs0, y, 0, y, CardPlace::kGap);
    pair(xs1, y, 0, y, CardPlace::kGap);
    pair(xs0, y, -h - w - off, y, CardPlace::kMargin);
    pair(xs1, y, h + w + off, y, CardPlace::kMargin);
  }
  for (double xs : {xs0, xs1}) {
    pair(xs, -0.4 * L, xs, -L / 2 - off, CardPlace::kEnd);
    pair(xs, 0.4 * L, xs, L / 2 + off, CardPlace::kEnd);
    // Beyond the gap's ends and diagonally off the outer corners the card
    // is bright too; a chessboard (dark, light, dark in a row, which a
    // homography can stretch into a tilted target) is dark there.
    pair(xs, -0.4 * L, 0, -L / 2 - off, CardPlace::kGapEnd);
    pair(xs, 0.4 * L, 0, L / 2 + off, CardPlace::kGapEnd);
    const double xo = xs < 0 ? -h - w - off : h + w + off;
    pair(xs, -0.4 * L, xo, -L / 2 - off, CardPlace::kDiagonal);
    pair(xs, 0.4 * L, xo, L / 2 + off, CardPlace::kDiagonal);
  }
  // The card's lit level: the upper quartile of its samples.
  std::array<float, 32> brights;
  for (int k = 0; k < n; ++k)
    brights[k] = pairs[k].bright;
  const int q = 3 * n / 4;
  std::nth_element(brights.begin(), brights.begin() + q, brights.begin() + n);
  const float lit = n > 0 ? brights[q] : 0;
  mark_gap_shadow(pairs.data(), n, lit, ratio);
  std::array<bool, 32> ok, explained;
  int beside = 0, beside_explained = 0;
  for (int k = 0; k < n; ++k) {
    const SamplePair &p = pairs[k];
    ok[k] = pair_agrees(p.dark, p.bright, ratio);
    explained[k] = !ok[k] && shadow_explains(p, ratio, lit);
    const bool at_side =
        p.place == CardPlace::kGap || p.place == CardPlace::kMargin;
    beside += at_side;
    beside_explained += at_side && explained[k];
  }
  const bool use_explained = 2 * beside_explained <= beside;
  int valid = 0, agree = 0;
  for (int k = 0; k < n; ++k) {
    if (use_explained && explained[k])
      continue;
    ++valid;
    agree += ok[k];
  }
  return valid >= 12 ? static_cast<double>(agree) / valid : 0.0;
}

namespace {

// The five regions across a target (margin, stripe, gap, stripe, margin;
// median levels) as one card under shadows: each card region lit or in a
// shadow of the card's lit level (its brightest region), each stripe the
// ratio of the lit level or in a shadow of it; one stripe and two card
// regions lit, so that the ratio is seen, and a stripe beside a card
// region in the same light has the ratio to it (else a dark background
// passes as a shadowed stripe and margin). The lit stripe is held to a
// third of ratio_agrees' tolerance: with that tolerance 12 more hypotheses
// per photograph frame passed the quick check (0.35 ms more verification);
// as it is, 2 more.
bool regions_lit_or_shadowed(const std::array<float, 5> &level, float ratio) {
  const float lit = std::max({level[0], level[2], level[4]});
  if (!(lit > 0) || *std::min_element(level.begin(), level.end()) < 0)
    return false;
  const auto close = [ratio](float r) {
    return std::abs(r - ratio) <= 0.03f + 0.1f * ratio;
  };
  std::array<bool, 5> in_light;
  int cards_lit = 0, stripes_lit = 0;
  for (int k = 0; k < 5; ++k) {
    const bool stripe = k == 1 || k == 3;
    const float f = level[k] / (stripe ? ratio * lit : lit);
    in_light[k] = stripe ? close(level[k] / lit) : f >= kShadowHigh;
    if (!in_light[k] && !(f >= kShadowLow && f < kShadowHigh))
      return false;
    (stripe ? stripes_lit : cards_lit) += in_light[k];
  }
  for (int s : {1, 3})
    for (int c : {s - 1, s + 1})
      if (in_light[s] == in_light[c] && !close(level[s] / level[c]))
        return false;
  return stripes_lit >= 1 && cards_lit >= 2;
}

// The quick check's samples: columns of the model (x in mm) at five
// heights along the stripe axis, within 0.3 of its length from the centre
// (the hypothesis may still be a few pixels off at the ends), each column
// read once when first needed. Medians of five: a shadow edge crossing
// the target spoils the heights where it passes, not the median. (The
// median of each place's three samples, then their ratio, mixed shadowed
// and lit places: it rejected the right hypotheses of ids 8-14 under a
// half-brightness strip.)
class QuickColumns {
public:
  static constexpr int kColumns = 13, kHeights = 5;
  QuickColumns(const LinearImage &img, const DetectorOptions &o,
               const Eigen::Matrix3d &H, double stripe_length_mm,
               const std::array<double, kColumns> &x_mm)
      : img_(img), o_(o), H_(H), length_(stripe_length_mm), x_(x_mm) {}

  /// Median over the heights of column d / column b; -1 where a sample is
  /// outside the image or not positive.
  float median_ratio(int d, int b) const {
    const auto &vd = column(d), &vb = column(b);
    std::array<float, kHeights> r;
    for (int k = 0; k < kHeights; ++k)
      r[k] = vd[k] >= 0 && vb[k] > 0 ? vd[k] / vb[k] : -1.0f;
    return median5(r);
  }
  /// Median level of a column; -1 when a sample is outside the image.
  float median_level(int c) const {
    std::array<float, kHeights> v = column(c);
    for (float &x : v)
      x = x >= 0 ? x : -1.0f; // NaN (outside) fails
    return median5(v);
  }

private:
  static float median5(std::array<float, kHeights> v) {
    std::sort(v.begin(), v.end());
    return v[kHeights / 2];
  }
  const std::array<float, kHeights> &column(int c) const {
    if (!read_[c]) {
      for (int k = 0; k < kHeights; ++k)
        v_[c][k] = sample(img_, o_, H_, x_[c], 0.15 * length_ * (k - 2));
      read_[c] = true;
    }
    return v_[c];
  }
  const LinearImage &img_;
  const DetectorOptions &o_;
  const Eigen::Matrix3d &H_;
  double length_;
  std::array<double, kColumns> x_;
  mutable std::array<std::array<float, kHeights>, kColumns> v_{};
  mutable std::array<bool, kColumns> read_{};
};

} // namespace

bool quick_photometric_check(const TargetHypothesis &hyp,
                             const TargetGeometry &g, const LinearImage &img,
                             const DetectorOptions &o) {
  const double w = g.stripe_width_mm, h = g.gap_mm / 2;
  const double off = std::max(0.2 * w, std::min(g.margin_mm, w) / 2);
  const double x0 = -h - w / 2, x1 = h + w / 2, xm = h + w + off;
  const double e = 0.2 * w;
  // Columns 0-4: margin, stripe, gap, stripe, margin at their middles;
  // 5-12: 0.2 w inside (dark) and outside (bright) each long side, in
  // pairs.
  const QuickColumns cols(img, o, hyp.H, g.stripe_length_mm,
                          {-xm, x0, 0, x1, xm, -h - w + e, -h - w - e, -h - e,
                           -h + e, h + e, h - e, h + w - e, h + w + e});
  auto agrees = [&](int dark, int bright) {
    return ratio_agrees(cols.median_ratio(dark, bright), hyp.ratio);
  };
  // Both stripes against the gap and one against its outer margin (a
  // shadow may lie along the other margin); or, when the gap is darker
  // than both margins (a shadow strip along it: ratio 0.436 read for
  // 0.218), both against their margins. Testing each stripe against the
  // gap or its margin alone let twice as many photo hypotheses through.
  if (agrees(1, 2) && agrees(3, 2))
    return agrees(3, 4) || agrees(1, 0);
  if (agrees(1, 0) && agrees(3, 4) && cols.median_ratio(2, 0) < kShadowedGap &&
      cols.median_ratio(2, 4) < kShadowedGap)
    return true;
  // A shadow strip inside one stripe or over a margin: each long side
  // against the card just across it, 0.2 w either side of the edge, where
  // one strip most often covers both samples or neither; all four sides
  // must agree.
  if (agrees(5, 6) && agrees(7, 8) && agrees(9, 10) && agrees(11, 12))
    return true;
  // Whole regions in shadow (two strips crossing over one stripe, a strip
  // along the gap and another over a stripe): each of the five regions
  // across the target lit or shadowed as a whole.
  return regions_lit_or_shadowed({cols.median_level(0), cols.median_level(1),
                                  cols.median_level(2), cols.median_level(3),
                                  cols.median_level(4)},
                                 hyp.ratio);
}

} // namespace poscom
