#include "poscom/detect/edge_fit.h"

#include "poscom/detect/edge_fit_probe.h"
#include "poscom/detect/gauss_table.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace poscom {
namespace {

// Pixels within this distance (px) of the line are fitted: the blurred step
// (sigma 0.6-0.9 px with the pixel's own width) is flat beyond 3 sigma.
constexpr double kBandPx = 3.0;
// Pixels this close to another line of the target see its blur too.
constexpr double kClearPx = 2.5;
// Fewer pixels than this do not fix a line's angle.
constexpr int kMinPixels = 24;
constexpr int kMaxIterations = 5;
// Converged when a step moves the line's ends less than kConvergedPx; a fit
// whose last step still moved them more than kMovingPx is not used.
constexpr double kConvergedPx = 1e-3;
constexpr double kMovingPx = 0.01;
// A refined line farther than this (px, at its ends) from the start is not
// the same edge.
constexpr double kMaxMovePx = 1.0;
// Tukey's constant for 95 % efficiency under Gaussian noise.
constexpr double kTukey = 4.685;
// Levels are fitted per stretch of this length (px) along the line: light
// varies along an edge (a gradient, a shadow boundary across it), and one
// pair of levels for a whole line biased it under either.
constexpr double kChunkPx = 12.0;
// A stretch needs this many pixels on each side of the edge.
constexpr int kMinSidePixels = 3;

struct Sample {
  // The pixel centre from the start line's point, along the start's normal
  // and direction.
  double qn, qm;
  float value;
  int chunk;
};

// Raw pixel -> fit coordinates over one stretch of a span: the lens map
// linearised at the stretch's centre (over +-6 px its curvature is far
// below 1e-3 px), so each pixel costs a multiply, not an undistortion.
struct LocalMap {
  Eigen::Vector2d raw_centre, fit_centre;
  Eigen::Matrix2d J = Eigen::Matrix2d::Identity();
  Eigen::Vector2d operator()(const Eigen::Vector2d &raw) const {
    return fit_centre + J * (raw - raw_centre);
  }
};

bool local_map(const EdgeFitLens *lens, const Eigen::Vector2d &raw,
               LocalMap &m) {
  m.raw_centre = raw;
  if (!lens) {
    m.fit_centre = raw;
    return true;
  }
  const auto f0 = lens->raw_to_fit(raw),
             fx = lens->raw_to_fit(raw + Eigen::Vector2d(1, 0)),
             fy = lens->raw_to_fit(raw + Eigen::Vector2d(0, 1));
  if (!f0 || !fx || !fy)
    return false;
  m.fit_centre = *f0;
  m.J.col(0) = *fx - *f0;
  m.J.col(1) = *fy - *f0;
  return true;
}

void gather(const LinearImage &img, const Line2 &start,
            const std::vector<EdgeSpan> &spans,
            const std::vector<Line2> &others, const EdgeFitLens *lens,
            std::vector<Sample> &out) {
  thread_local std::vector<std::pair<Eigen::Vector2d, double>> other_lines;
  other_lines.clear();
  for (const Line2 &o : others)
    other_lines.emplace_back(o.normal, o.normal.dot(o.point));
  // Raw pixels are scanned a little wider than the band: the lens bends
  // and scales the line between fit coordinates and the image.
  const double band_raw = kBandPx + (lens ? 1.0 : 0.0);
  int chunk0 = 0;
  thread_local std::vector<LocalMap> maps;
  for (const EdgeSpan &sp : spans) {
    const Eigen::Vector2d d = sp.B - sp.A;
    const double len = d.norm();
    if (!(len > 1))
      continue;
    const Eigen::Vector2d u = d / len;
    const int chunks =
        std::max(1, static_cast<int>(std::lround(len / kChunkPx)));
    const double chunk_len = len / chunks;
    const Eigen::Vector2d rA = lens ? lens->fit_to_raw(sp.A) : sp.A,
                          rB = lens ? lens->fit_to_raw(sp.B) : sp.B;
    const Eigen::Vector2d rd = rB - rA;
    const double rlen = rd.norm();
    if (!(rlen > 1) || !rA.allFinite() || !rB.allFinite())
      continue;
    const Eigen::Vector2d ru = rd / rlen, rn(-ru.y(), ru.x());
    maps.resize(chunks);
    bool mapped = true;
    for (int k = 0; k < chunks; ++k)
      mapped = mapped &&
               local_map(lens, rA + ((k + 0.5) * rlen / chunks) * ru, maps[k]);
    if (!mapped)
      continue;
    // Scan lines along the image axis nearest the line (rows for a line
    // nearer horizontal), and on each only the few pixels within the band.
    const bool rows = std::abs(rn.y()) >= std::abs(rn.x());
    const double na = rows ? rn.y() : rn.x(), nb = rows ? rn.x() : rn.y();
    const double c0 = rn.dot(rA);
    const double b_lo =
                     std::min(rows ? rA.x() : rA.y(), rows ? rB.x() : rB.y()) -
                     band_raw,
                 b_hi =
                     std::max(rows ? rA.x() : rA.y(), rows ? rB.x() : rB.y()) +
                     band_raw;
    const int size_b = rows ? img.width : img.height,
              size_a = rows ? img.height : img.width;
    const double reach = band_raw / std::abs(na);
    const int bi0 = static_cast<int>(std::ceil(std::max(0.0, b_lo))),
              bi1 = static_cast<int>(std::floor(std::min(size_b - 1.0, b_hi)));
    for (int bi = bi0; bi <= bi1; ++bi) {
      // The raw chord crosses scan line bi at a = (c0 - nb * bi) / na.
      const double a_line = (c0 - nb * bi) / na;
      const int a0 = static_cast<int>(std::ceil(std::max(0.0, a_line - reach))),
                a1 = static_cast<int>(
                    std::floor(std::min(size_a - 1.0, a_line + reach)));
      for (int ai = a0; ai <= a1; ++ai) {
        const int x = rows ? bi : ai, y = rows ? ai : bi;
        const Eigen::Vector2d raw(x, y);
        const double rt = ru.dot(raw - rA);
        const int k = std::min(
            chunks - 1, std::max(0, static_cast<int>(rt / rlen * chunks)));
        const Eigen::Vector2d p = lens ? maps[k](raw) : raw;
        const double t = u.dot(p - sp.A);
        const Eigen::Vector2d q = p - start.point;
        const double qn = start.normal.dot(q);
        if (t < 0 || t > len || std::abs(qn) > kBandPx)
          continue;
        bool clear = true;
        for (const auto &[on, oc] : other_lines)
          clear = clear && std::abs(on.dot(p) - oc) >= kClearPx;
        if (clear)
          out.push_back(
              {qn, start.dir.dot(q), img.at(x, y),
               chunk0 + std::min(chunks - 1, static_cast<int>(t / chunk_len))});
      }
    }
    chunk0 += chunks;
  }
}

double median_abs(const std::vector<double> &v) {
  if (v.empty())
    return 0;
  thread_local std::vector<double> a;
  a.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i)
    a[i] = std::abs(v[i]);
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  return a[a.size() / 2];
}

// Start levels of each stretch (means of its pixels well off the edge, on
// the -n0 and +n0 sides: the fit refines them, and the robust weights
// follow from its residuals); the pixels of stretches with too few on a
// side are dropped and the stretches renumbered. Returns their number.
int start_levels(std::vector<Sample> &px, std::vector<double> &neg_level,
                 std::vector<double> &pos_level) {
  int chunks = 0;
  for (const Sample &s : px)
    chunks = std::max(chunks, s.chunk + 1);
  thread_local std::vector<double> sum_neg, sum_pos;
  thread_local std::vector<int> n_neg, n_pos, index;
  sum_neg.assign(chunks, 0);
  sum_pos.assign(chunks, 0);
  n_neg.assign(chunks, 0);
  n_pos.assign(chunks, 0);
  index.assign(chunks, -1);
  for (const Sample &s : px) {
    const double d = s.qn;
    if (d < -1.5) {
      sum_neg[s.chunk] += s.value;
      ++n_neg[s.chunk];
    } else if (d > 1.5) {
      sum_pos[s.chunk] += s.value;
      ++n_pos[s.chunk];
    }
  }
  neg_level.clear();
  pos_level.clear();
  for (int k = 0; k < chunks; ++k)
    if (n_neg[k] >= kMinSidePixels && n_pos[k] >= kMinSidePixels) {
      index[k] = static_cast<int>(neg_level.size());
      neg_level.push_back(sum_neg[k] / n_neg[k]);
      pos_level.push_back(sum_pos[k] / n_pos[k]);
    }
  size_t keep = 0;
  for (const Sample &s : px)
    if (index[s.chunk] >= 0) {
      px[keep] = s;
      px[keep++].chunk = index[s.chunk];
    }
  px.resize(keep);
  return static_cast<int>(neg_level.size());
}

// The samples' coordinates and values as arrays ordered by stretch;
// first[k] .. first[k + 1] are stretch k's.
void by_stretch(const std::vector<Sample> &px, int chunks,
                std::vector<double> &qn, std::vector<double> &qm,
                std::vector<double> &val, std::vector<int> &first) {
  first.assign(chunks + 1, 0);
  for (const Sample &s : px)
    ++first[s.chunk + 1];
  for (int k = 0; k < chunks; ++k)
    first[k + 1] += first[k];
  thread_local std::vector<int> next;
  next.assign(first.begin(), first.end() - 1);
  qn.resize(px.size());
  qm.resize(px.size());
  val.resize(px.size());
  for (const Sample &s : px) {
    const int i = next[s.chunk]++;
    qn[i] = s.qn;
    qm[i] = s.qm;
    val[i] = s.value;
  }
}

// The line's current angle (as cos, sin), offset and blur.
struct Trig {
  double ct, st, c, s;
};

// One stretch's share of the normal equations: the shared block (angle,
// offset, blur; upper triangle), its levels' block, the cross terms and
// the right-hand sides.
struct StretchSums {
  double h00 = 0, h01 = 0, h02 = 0, h11 = 0, h12 = 0, h22 = 0;
  double b0 = 0, b1 = 0, b2 = 0;
  double l00 = 0, l01 = 0, l11 = 0, bl0 = 0, bl1 = 0;
  double x00 = 0, x10 = 0, x20 = 0, x01 = 0, x11 = 0, x21 = 0;

  void add_to(int il, Eigen::MatrixXd &A, Eigen::VectorXd &b) const {
    A(0, 0) += h00;
    A(0, 1) += h01;
    A(0, 2) += h02;
    A(1, 1) += h11;
    A(1, 2) += h12;
    A(2, 2) += h22;
    A(1, 0) = A(0, 1);
    A(2, 0) = A(0, 2);
    A(2, 1) = A(1, 2);
    b[0] += b0;
    b[1] += b1;
    b[2] += b2;
    A(il, il) = l00;
    A(il, il + 1) = A(il + 1, il) = l01;
    A(il + 1, il + 1) = l11;
    A(0, il) = A(il, 0) = x00;
    A(1, il) = A(il, 1) = x10;
    A(2, il) = A(il, 2) = x20;
    A(0, il + 1) = A(il + 1, 0) = x01;
    A(1, il + 1) = A(il + 1, 1) = x11;
    A(2, il + 1) = A(il + 1, 2) = x21;
    b[il] = bl0;
    b[il + 1] = bl1;
  }
};

// One pixel's share: residual r_i at normalised offset u across the edge,
// where the step model is Phi and its slope phi; `along`: the pixel's
// offset along the line (the angle's lever).
inline void add_pixel(StretchSums &S, double r_i, double u, double Phi,
                      double phi, double along, double step, double inv_s,
                      double inv_c) {
  const double r = r_i * inv_c;
  if (std::abs(r) >= 1)
    return;
  const double w = (1 - r * r) * (1 - r * r);
  const double g = step * phi * inv_s;
  const double j0 = g * along, j1 = -g, j2 = -g * u;
  const double j_lo = 1 - Phi, j_hi = Phi;
  const double wj0 = w * j0, wj1 = w * j1, wj2 = w * j2, wr = w * r_i;
  S.h00 += wj0 * j0;
  S.h01 += wj0 * j1;
  S.h02 += wj0 * j2;
  S.h11 += wj1 * j1;
  S.h12 += wj1 * j2;
  S.h22 += wj2 * j2;
  S.b0 += wr * j0;
  S.b1 += wr * j1;
  S.b2 += wr * j2;
  S.l00 += w * j_lo * j_lo;
  S.l01 += w * j_lo * j_hi;
  S.l11 += w * j_hi * j_hi;
  S.bl0 += wr * j_lo;
  S.bl1 += wr * j_hi;
  S.x00 += wj0 * j_lo;
  S.x10 += wj1 * j_lo;
  S.x20 += wj2 * j_lo;
  S.x01 += wj0 * j_hi;
  S.x11 += wj1 * j_hi;
  S.x21 += wj2 * j_hi;
}

StretchSums sum_stretch(const GaussTables &G, const Trig &t, double lo,
                        double hi, double inv_c, const double *qn,
                        const double *qm, const double *val, int n) {
  StretchSums S;
  const double step = hi - lo, inv_s = 1 / t.s;
  for (int i = 0; i < n; ++i) {
    const double u = (t.ct * qn[i] + t.st * qm[i] - t.c) * inv_s;
    double Phi, phi;
    G.at(u, Phi, phi);
    add_pixel(S, val[i] - (lo + step * Phi), u, Phi, phi,
              t.ct * qm[i] - t.st * qn[i], step, inv_s, inv_c);
  }
  return S;
}

// The same at the start (angle 0, offset 0), from the residuals and model
// values the robust scale was computed with: one table lookup per pixel
// fewer.
StretchSums sum_stretch_at_start(double lo, double hi, double inv_s,
                                 double inv_c, const double *qn,
                                 const double *qm, const double *res,
                                 const double *Phi, const double *phi, int n) {
  StretchSums S;
  const double step = hi - lo;
  for (int i = 0; i < n; ++i)
    add_pixel(S, res[i], qn[i] * inv_s, Phi[i], phi[i], qm[i], step, inv_s,
              inv_c);
  return S;
}

// Standard error of the line's offset at its ends (half_len from its
// centre), from the last normal equations A and the residuals' scale:
// sqrt(var(c) + half_len^2 var(angle)). The levels of each stretch touch
// only the three shared parameters (angle, offset, blur), so their
// covariance is the inverse of A's Schur complement onto those: 2x2
// blocks per stretch, no P x P factorisation per line. The scale is the
// robust scale of the start's residuals (floored at 2 % of the step), so
// the error is, if anything, overestimated. -1 when singular.
double end_sigma(const Eigen::MatrixXd &A, double scale, double half_len) {
  Eigen::Matrix3d S = A.topLeftCorner<3, 3>();
  for (int il = 3; il + 1 < A.rows(); il += 2) {
    const Eigen::Matrix2d L = A.block<2, 2>(il, il);
    const Eigen::Matrix<double, 3, 2> C = A.block<3, 2>(0, il);
    if (!(std::abs(L.determinant()) > 1e-12 * L.squaredNorm()))
      return -1;
    S -= C * L.inverse() * C.transpose();
  }
  const Eigen::Matrix3d cov = S.inverse();
  const double v =
      scale * scale * (cov(1, 1) + half_len * half_len * cov(0, 0));
  return v > 0 && std::isfinite(v) ? std::sqrt(v) : -1;
}

} // namespace

std::optional<Line2> fit_edge_model(const LinearImage &img, const Line2 &start,
                                    const std::vector<EdgeSpan> &spans,
                                    const std::vector<Line2> &others,
                                    const EdgeFitLens *lens,
                                    EdgeFitStats *stats,
                                    const EdgeFitRadialProbe *probe) {
  thread_local std::vector<Sample> px;
  px.clear();
  gather(img, start, spans, others, lens, px);
  Eigen::Vector2d n0 = start.normal, m0 = start.dir;
  std::vector<double> lo, hi;
  const int chunks = start_levels(px, lo, hi);
  const int n = static_cast<int>(px.size());
  if (n < kMinPixels || chunks == 0)
    return std::nullopt;
  // The normal turned to point dark -> bright (m0 with it: n0 = m0 turned
  // +90 deg, as Line2 keeps them), by the majority of the stretches.
  int dark_negative = 0;
  for (int k = 0; k < chunks; ++k)
    dark_negative += lo[k] < hi[k];
  if (2 * dark_negative < chunks) {
    n0 = -n0;
    m0 = -m0;
    lo.swap(hi);
  }
  double half_len = 0;
  const double turn = n0.dot(start.normal); // -1: the normal was turned
  for (Sample &s : px) {
    s.qn *= turn;
    s.qm *= turn;
    half_len = std::max(half_len, std::abs(s.qm));
  }
  // The pixels by stretch, as arrays: the normal equations are summed per
  // stretch in registers (~330 pixels x 4 passes per line, 6 lines per
  // target: 40 % of a detection on the plain cell).
  thread_local std::vector<double> qn, qm, val;
  thread_local std::vector<int> first;
  by_stretch(px, chunks, qn, qm, val, first);
  // x = angle (rad from n0), offset c (px along the normal), blur s (px),
  // then dark and bright of each stretch.
  const int P = 3 + 2 * chunks;
  Eigen::VectorXd x(P);
  x[0] = 0;
  x[1] = 0;
  x[2] = 0.6;
  for (int k = 0; k < chunks; ++k) {
    x[3 + 2 * k] = lo[k];
    x[4 + 2 * k] = hi[k];
  }
  thread_local std::vector<double> res;
  res.resize(n);
  Eigen::MatrixXd A(P, P);
  Eigen::VectorXd b(P);
  int it = 0;
  double last_move = 0;
  const GaussTables &G = gauss();
  // Robust scale from the start's residuals, kept for the iterations; the
  // model values are kept for the first iteration, which starts there.
  thread_local std::vector<double> Phi0, phi0;
  Phi0.resize(n);
  phi0.resize(n);
  const double inv_s0 = 1 / x[2];
  for (int k = 0; k < chunks; ++k) {
    const double lo_k = x[3 + 2 * k], step = x[4 + 2 * k] - lo_k;
    for (int i = first[k]; i < first[k + 1]; ++i) {
      G.at(qn[i] * inv_s0, Phi0[i], phi0[i]);
      res[i] = val[i] - (lo_k + step * Phi0[i]);
    }
  }
  // Floored at 2 % of the step: on a noise-free image the residuals are
  // the model's own error (a sharp edge is a pixel-wide ramp, not a
  // Gaussian), and a scale of zero would weigh out the edge itself.
  double mean_step = 0;
  for (int k = 0; k < chunks; ++k)
    mean_step += std::abs(x[4 + 2 * k] - x[3 + 2 * k]) / chunks;
  const double scale =
      std::max({1e-4, 0.02 * mean_step, 1.4826 * median_abs(res)});
  const double inv_c = 1 / (kTukey * scale);
  for (; it < kMaxIterations; ++it) {
    // The normal equations by blocks: the three shared parameters (angle,
    // offset, blur), each stretch's two levels, and their cross terms; a
    // pixel touches one stretch only.
    A.setZero();
    b.setZero();
    const Trig t{std::cos(x[0]), std::sin(x[0]), x[1], x[2]};
    for (int k = 0; k < chunks; ++k) {
      const int il = 3 + 2 * k, i0 = first[k], m = first[k + 1] - i0;
      const StretchSums S =
          it == 0
              ? sum_stretch_at_start(x[il], x[il + 1], inv_s0, inv_c, &qn[i0],
                                     &qm[i0], &res[i0], &Phi0[i0], &phi0[i0], m)
              : sum_stretch(G, t, x[il], x[il + 1], inv_c, &qn[i0], &qm[i0],
                            &val[i0], m);
      S.add_to(il, A, b);
    }
    A.diagonal() *= 1 + 1e-9;
    const Eigen::VectorXd dx = A.ldlt().solve(b);
    if (!dx.allFinite())
      return std::nullopt;
    x += dx;
    if (!(x[2] > 0.2 && x[2] < 3))
      return std::nullopt;
    last_move = std::abs(dx[1]) + std::abs(dx[0]) * half_len;
    if (last_move < kConvergedPx)
      break;
  }
  // Still moving: the edge does not look like the model (no fit at all
  // beats a half-finished one).
  if (last_move > kMovingPx)
    return std::nullopt;
  if (std::abs(x[1]) + std::abs(std::sin(x[0])) * half_len > kMaxMovePx)
    return std::nullopt;
  Line2 out;
  out.normal = std::cos(x[0]) * n0 + std::sin(x[0]) * m0;
  out.normal.normalize();
  out.dir = Eigen::Vector2d(out.normal.y(), -out.normal.x());
  out.point = start.point + x[1] * out.normal;
  out.inliers = n;
  out.rms_px = start.rms_px;
  if (stats) {
    stats->pixels += n;
    stats->iterations += it + 1;
    stats->blur_px = x[2];
    stats->end_sigma_px = end_sigma(A, scale, half_len);
    if (probe)
      probe_radial(*probe, start.point, n0, m0, x, A, first, qn.data(),
                   qm.data(), val.data(), scale, kTukey, *stats);
  }
  return out;
}

} // namespace poscom
