#include "poscom/detect/verification.h"

#include "poscom/detect/edge_fit.h"
#include "poscom/detect/fit_coordinates.h"
#include "poscom/detect/homography.h"
#include "poscom/detect/line_support.h"
#include "poscom/detect/radial_term.h"

#include <algorithm>
#include <cmath>

namespace poscom {
namespace {

// The six lines of the target graph: four long stripe sides, two short
// lines each made of both stripes' ends. Vertex pairs are model indices.
struct ModelLine {
  int parts;
  int ends[2][2];
  double nx, ny; // outward (dark -> bright) normal in the model
};
constexpr ModelLine kModelLines[6] = {
    {1, {{0, 3}, {0, 0}}, -1, 0}, {1, {{1, 2}, {0, 0}}, 1, 0},
    {1, {{4, 7}, {0, 0}}, -1, 0}, {1, {{5, 6}, {0, 0}}, 1, 0},
    {2, {{0, 1}, {4, 5}}, 0, -1}, {2, {{3, 2}, {7, 6}}, 0, 1}};
// Vertex i is the intersection of lines kVertexLines[i][0] and [1].
constexpr int kVertexLines[8][2] = {{0, 4}, {1, 4}, {1, 5}, {0, 5},
                                    {2, 4}, {3, 4}, {3, 5}, {2, 5}};

// The stripe neighbour of vertex i other than j (i, j adjacent corners).
int other_neighbour(int i, int j) {
  const int base = i / 4 * 4, next = base + (i + 1) % 4;
  return next != j ? next : base + (i + 3) % 4;
}

Eigen::Vector2d image_normal(const Eigen::Matrix3d &H, const ModelLine &ml,
                             const Eigen::Vector2d &P, const Eigen::Vector2d &Q,
                             const Eigen::Vector2d &A,
                             const Eigen::Vector2d &B) {
  const Eigen::Vector2d M = 0.5 * (P + Q);
  const Eigen::Vector2d side =
      apply_homography(H, M + Eigen::Vector2d(ml.nx, ml.ny)) -
      apply_homography(H, M);
  const Eigen::Vector2d u = (B - A).normalized();
  Eigen::Vector2d n(-u.y(), u.x());
  return n.dot(side) < 0 ? Eigen::Vector2d(-n) : n;
}

struct LineFits {
  std::array<Line2, 6> lines;
  std::vector<float> ratios, darks, brights;
  double min_coverage = 1e9;
  int points = 0;
  /// RMS over the six lines of their ends' standard error after the edge
  /// model fit (edge_fit.h; the edge points' for a line it left); 0
  /// before it.
  double line_sigma_px = 0;
  /// The target's radial term (radial_term.h) as the edge model fit's
  /// probe measured it: lambda, its standard error and the bend it gives
  /// (px); 0 without a probe.
  double radial_lambda = 0, radial_sigma = 0, radial_bend_px = 0;
};

bool refit_lines(const Eigen::Matrix3d &H, const TargetGeometry &g, float ratio,
                 double tol, const std::vector<const EdgeSegment *> &segs,
                 const LinearImage &img, const DetectorOptions &o,
                 LineFits &out) {
  const auto v = g.vertices_2d_mm();
  out = LineFits{};
  for (int l = 0; l < 6; ++l) {
    const ModelLine &ml = kModelLines[l];
    Support s;
    int parts_seen = 0;
    for (int p = 0; p < ml.parts; ++p) {
      const size_t before = s.pts.size();
      const int i = ml.ends[p][0], j = ml.ends[p][1];
      const Eigen::Vector2d &P = v[i], &Q = v[j];
      Part q;
      q.A = apply_homography(H, P);
      q.B = apply_homography(H, Q);
      q.len = (q.B - q.A).norm();
      const Eigen::Vector2d CA = apply_homography(H, v[other_neighbour(i, j)]),
                            CB = apply_homography(H, v[other_neighbour(j, i)]);
      if (!q.A.allFinite() || !q.B.allFinite() || !CA.allFinite() ||
          !CB.allFinite() || q.len < 2 || (CA - q.A).norm() < 1 ||
          (CB - q.B).norm() < 1)
        return false;
      q.u = (q.B - q.A) / q.len;
      q.n = image_normal(H, ml, P, Q, q.A, q.B);
      q.cross_a = (CA - q.A).normalized();
      q.cross_b = (CB - q.B).normalized();
      gather_part(q, ratio, tol, segs, img, o, s);
      parts_seen += s.pts.size() > before;
    }
    const double coverage = s.usable_px > 0 ? s.covered_px / s.usable_px : 0;
    out.min_coverage = std::min(out.min_coverage, coverage);
    // Short lines of small targets have few usable points; 4 still fix a
    // line when the coverage is there (3 for a short line, whose two parts
    // span the whole target: under strong tilt one part may be untraced;
    // 2 when they come from both parts, as on stripes 8-12 px wide, whose
    // ends leave one or two profiles clear of the corners' blur).
    const size_t min_points = ml.parts == 1 ? 4 : parts_seen == 2 ? 2 : 3;
    if (coverage < o.min_edge_coverage || s.pts.size() < min_points)
      return false;
    const auto line = fit_line_robust(s.pts);
    if (!line || line->inliers < static_cast<int>(min_points))
      return false;
    out.lines[l] = *line;
    out.points += line->inliers;
    out.ratios.insert(out.ratios.end(), s.ratios.begin(), s.ratios.end());
    out.darks.insert(out.darks.end(), s.darks.begin(), s.darks.end());
    out.brights.insert(out.brights.end(), s.brights.begin(), s.brights.end());
  }
  return true;
}

// Variance of a line fitted through N edge points spread evenly along
// it, at its ends: rms^2 (1/N + 3/N).
double edge_point_end_variance(const Line2 &l) {
  return l.inliers > 0 ? 4 * l.rms_px * l.rms_px / l.inliers : 0;
}

// Each of the six lines refitted from the pixels across it (edge_fit.h),
// over its parts between the current vertices; a line whose fit does not
// converge keeps its edge-point fit.
void refine_from_pixels(const Eigen::Matrix3d &H, const TargetGeometry &g,
                        const LinearImage &img, const DetectorOptions &o,
                        LineFits &fits,
                        const EdgeFitRadialProbe *probe = nullptr) {
  EdgeFitLens lens;
  if (!fit_is_raw(o)) {
    lens.fit_to_raw = [&o](const Eigen::Vector2d &p) {
      return fit_to_raw(o, p);
    };
    lens.raw_to_fit = [&o](const Eigen::Vector2d &p) {
      return raw_to_fit(o, p);
    };
  }
  const auto v = g.vertices_2d_mm();
  std::array<Line2, 6> refined = fits.lines;
  std::array<std::vector<EdgeSpan>, 6> line_spans;
  double sum_var = 0, info = 0, grad = 0;
  for (int l = 0; l < 6; ++l) {
    const ModelLine &ml = kModelLines[l];
    std::vector<EdgeSpan> &spans = line_spans[l];
    for (int p = 0; p < ml.parts; ++p)
      spans.push_back({apply_homography(H, v[ml.ends[p][0]]),
                       apply_homography(H, v[ml.ends[p][1]])});
    std::vector<Line2> others;
    for (int k = 0; k < 6; ++k)
      if (k != l)
        others.push_back(fits.lines[k]);
    EdgeFitStats st;
    const auto line =
        fit_edge_model(img, fits.lines[l], spans, others,
                       fit_is_raw(o) ? nullptr : &lens, &st, probe);
    if (line) {
      refined[l] = *line;
      info += st.radial_information;
      grad += st.radial_gradient;
    }
    sum_var += line && st.end_sigma_px > 0
                   ? st.end_sigma_px * st.end_sigma_px
                   : edge_point_end_variance(fits.lines[l]);
  }
  fits.lines = refined;
  fits.line_sigma_px = std::sqrt(sum_var / 6);
  if (probe && info > 0) {
    fits.radial_lambda = grad / info;
    fits.radial_sigma = 1 / std::sqrt(info);
    fits.radial_bend_px =
        radial_term_bend_px(line_spans, *probe, fits.radial_lambda);
  }
}

bool vertices_from_lines(const LineFits &f,
                         std::array<Eigen::Vector2d, 8> &vert) {
  for (int i = 0; i < 8; ++i) {
    const auto x =
        intersect(f.lines[kVertexLines[i][0]], f.lines[kVertexLines[i][1]]);
    if (!x)
      return false;
    vert[i] = *x;
  }
  return true;
}

bool stripes_well_formed(const std::array<Eigen::Vector2d, 8> &v,
                         const DetectorOptions &o) {
  for (int s = 0; s < 2; ++s) {
    const std::vector<Eigen::Vector2d> q = {v[4 * s], v[4 * s + 1],
                                            v[4 * s + 2], v[4 * s + 3]};
    if (!(signed_area(q) < -o.min_stripe_width_px * o.min_stripe_width_px))
      return false;
    if ((q[1] - q[0]).norm() < o.min_stripe_width_px ||
        (q[2] - q[3]).norm() < o.min_stripe_width_px)
      return false;
  }
  return true;
}

// Segments whose extent overlaps the hypothesis's predicted outline grown
// by its own size (the refit moves vertices by a few pixels only): the
// line gathering then scans these instead of every segment of the frame,
// which on busy frames made verification cost O(hypotheses x segments).
std::vector<const EdgeSegment *>
nearby_segments(const Eigen::Matrix3d &H, const TargetGeometry &g,
                const std::vector<EdgeSegment> &segs) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto &v : g.vertices_2d_mm()) {
    const Eigen::Vector2d p = apply_homography(H, v);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::vector<const EdgeSegment *> out;
  if (!lo.allFinite() || !hi.allFinite())
    return out;
  const double grow = 10 + 0.5 * (hi - lo).maxCoeff();
  lo.array() -= grow;
  hi.array() += grow;
  for (const EdgeSegment &s : segs) {
    const Eigen::Vector2d e0 = s.line.point + s.t_min * s.line.dir,
                          e1 = s.line.point + s.t_max * s.line.dir;
    if (std::max(e0.x(), e1.x()) >= lo.x() &&
        std::min(e0.x(), e1.x()) <= hi.x() &&
        std::max(e0.y(), e1.y()) >= lo.y() &&
        std::min(e0.y(), e1.y()) <= hi.y())
      out.push_back(&s);
  }
  return out;
}

// Before the edge model fit the checks pass more, and the checks after it
// decide: the fit moves the lines by a few hundredths of a pixel, which
// can carry a target across the agreement limit, and it fits the vertices
// up to 4x closer than the edge points do (a target at 0.08 px before and
// 0.022 px after it; noisy low-contrast targets at up to 1.4 px before
// and under 0.1 px after).
constexpr double kPreRefitMaxRmsPx = 1.4;
constexpr double kRefitAgreementSlack = 0.05;

// The checks on a target's homography H, set with its vertices: the model
// fits the eight vertices, and the photometry agrees.
bool check_fitted(const TargetGeometry &g, const LinearImage &img,
                  const DetectorOptions &o, VerifiedTarget &t,
                  DetectorRejection &why, bool before_refit) {
  const double max_rms =
      before_refit ? std::max(kPreRefitMaxRmsPx, o.max_homography_rms_px)
                   : o.max_homography_rms_px;
  const double min_agreement =
      o.min_photometric_agreement - (before_refit ? kRefitAgreementSlack : 0);
  const auto model = g.vertices_2d_mm();
  double ss = 0;
  for (int i = 0; i < 8; ++i)
    ss += (apply_homography(t.H, model[i]) - t.vertices_fit[i]).squaredNorm();
  t.homography_rms_px = std::sqrt(ss / 8);
  const bool unexplained =
      !before_refit && t.line_sigma_px > 0 &&
      t.homography_rms_px > o.residual_floor_px &&
      t.homography_rms_px > o.max_residual_sigmas * t.line_sigma_px;
  if (t.homography_rms_px > max_rms || unexplained) {
    why = DetectorRejection::kHomographyResidual;
    return false;
  }
  // The reported vertices are the model's under the fitted homography: all
  // six lines then fix every vertex, not only the two through it (the
  // 8-vertex fit has 8 parameters for 16 coordinates). Vertex RMS on the
  // accuracy renders 0.027 px, 0.032 px with the line intersections.
  for (int i = 0; i < 8; ++i)
    t.vertices_fit[i] = apply_homography(t.H, model[i]);
  t.photometric_agreement = photometric_agreement(t.H, g, t.ratio, img, o);
  if (t.photometric_agreement < min_agreement) {
    why = DetectorRejection::kPhotometric;
    return false;
  }
  return true;
}

} // namespace

std::optional<VerifiedTarget>
verify_hypothesis(const TargetHypothesis &hyp, const TargetGeometry &g,
                  const std::vector<EdgeSegment> &segs, const LinearImage &img,
                  const DetectorOptions &o, DetectorRejection &why) {
  const auto model = g.vertices_2d_mm();
  const std::vector<Eigen::Vector2d> model_v(model.begin(), model.end());
  Eigen::Matrix3d H = hyp.H;
  VerifiedTarget t;
  LineFits fits;
  const auto near = nearby_segments(H, g, segs);
  // Pass 1 gathers loosely around the prediction from one stripe, later
  // passes tightly around the refitted target.
  for (double tol :
       {std::max(3.0, 4 * o.support_distance_px),
        std::max(1.5, 2 * o.support_distance_px), o.support_distance_px}) {
    if (!refit_lines(H, g, hyp.ratio, tol, near, img, o, fits)) {
      why = DetectorRejection::kMissingEdge;
      return std::nullopt;
    }
    if (!vertices_from_lines(fits, t.vertices_fit) ||
        !stripes_well_formed(t.vertices_fit, o)) {
      why = DetectorRejection::kBadGeometry;
      return std::nullopt;
    }
    const auto H8 =
        fit_homography(model_v, {t.vertices_fit.begin(), t.vertices_fit.end()});
    if (!H8) {
      why = DetectorRejection::kBadGeometry;
      return std::nullopt;
    }
    H = *H8;
  }
  t.H = H;
  t.ratio = hyp.ratio;
  t.lines = fits.lines;
  if (!check_fitted(g, img, o, t, why, o.edge_model_fit))
    return std::nullopt;
  t.min_coverage = fits.min_coverage;
  t.point_ratios = std::move(fits.ratios);
  t.point_dark = std::move(fits.darks);
  t.point_bright = std::move(fits.brights);
  t.edge_points = fits.points;
  return t;
}

namespace {

// The target with its refitted lines `fits`: vertices and homography from
// them and the checks again. Without a usable refit the edge-point fit
// stands, under the limits themselves, not the slack it was let through
// with; `refitted` says which it was.
bool adopt_refined(VerifiedTarget &t, const TargetGeometry &g,
                   const LinearImage &img, const DetectorOptions &o,
                   const LineFits &fits, DetectorRejection &why,
                   bool &refitted) {
  refitted = false;
  auto unrefined_passes = [&] {
    if (t.homography_rms_px > o.max_homography_rms_px) {
      why = DetectorRejection::kHomographyResidual;
      return false;
    }
    if (t.photometric_agreement < o.min_photometric_agreement) {
      why = DetectorRejection::kPhotometric;
      return false;
    }
    return true;
  };
  std::array<Eigen::Vector2d, 8> v;
  if (!vertices_from_lines(fits, v) || !stripes_well_formed(v, o))
    return unrefined_passes();
  const auto model = g.vertices_2d_mm();
  const auto H8 =
      fit_homography({model.begin(), model.end()}, {v.begin(), v.end()});
  if (!H8)
    return unrefined_passes();
  VerifiedTarget r = t;
  r.H = *H8;
  r.vertices_fit = v;
  r.lines = fits.lines;
  r.line_sigma_px = fits.line_sigma_px;
  refitted = true;
  if (!check_fitted(g, img, o, r, why, false))
    return false;
  t = std::move(r);
  return true;
}

// A line through a smooth map: the chord of two of its points 20 px
// either side of its centroid (the map bends it by far less than a pixel
// there).
template <class Map> std::optional<Line2> map_line(const Line2 &l, Map map) {
  const auto a = map(Eigen::Vector2d(l.point - 20 * l.dir)),
             b = map(Eigen::Vector2d(l.point + 20 * l.dir)), p = map(l.point);
  if (!a || !b || !p)
    return std::nullopt;
  Line2 out = l;
  out.point = *p;
  out.dir = (*b - *a).normalized();
  out.normal = Eigen::Vector2d(-out.dir.y(), out.dir.x());
  return out;
}

// Maps the target's vertices and lines through `map` and refits its
// homography to the vertices; false where the map fails.
template <class Map>
bool map_target(VerifiedTarget &t, const TargetGeometry &g, Map map) {
  for (auto &v : t.vertices_fit) {
    const auto m = map(v);
    if (!m)
      return false;
    v = *m;
  }
  for (auto &l : t.lines) {
    const auto m = map_line(l, map);
    if (!m)
      return false;
    l = *m;
  }
  const auto model = g.vertices_2d_mm();
  const auto H = fit_homography({model.begin(), model.end()},
                                {t.vertices_fit.begin(), t.vertices_fit.end()});
  if (!H)
    return false;
  t.H = *H;
  return true;
}

// The target refined in the coordinates of its own radial term `lambda`,
// from the straight refit `fits`, and brought back to raw pixels: the
// vertices through the term, the homography refitted to them (it serves
// sampling: the mark, the centre). false when the term cannot map the
// target or the target fails a check there.
bool refine_with_radial_term(VerifiedTarget &t, const TargetGeometry &g,
                             const LinearImage &img, const DetectorOptions &o,
                             const LineFits &fits, double lambda,
                             DetectorRejection &why) {
  const auto lens = std::make_shared<const RadialTermLens>(img.frame, lambda);
  DetectorOptions ot = o;
  ot.lens = lens;
  VerifiedTarget c = t;
  c.lines = fits.lines;
  if (!map_target(
          c, g, [&](const Eigen::Vector2d &p) { return lens->raw_to_fit(p); }))
    return false;
  LineFits curved;
  curved.lines = c.lines;
  refine_from_pixels(c.H, g, img, ot, curved);
  // Only a refit in the term's coordinates: the unrefined fallback would
  // bring back the straight edge points' target under the term's name.
  bool refitted = false;
  if (!adopt_refined(c, g, img, ot, curved, why, refitted) || !refitted)
    return false;
  if (!map_target(
          c, g, [&](const Eigen::Vector2d &p) { return lens->fit_to_raw(p); }))
    return false;
  c.radial_term = lambda;
  t = std::move(c);
  return true;
}

// One target's radial term is known to 0.01-0.02 (standard error) on the
// distorted recall class, a bend of 0.005-0.015 px at the line ends. Used
// as measured it made the plain class's vertices worse (0.0085 -> 0.0104
// px RMS); past 3 standard errors only, it left most of the distorted
// class's curvature (0.0185 px). Shrunk towards 0 by its relative
// variance, lambda (1 - sigma^2 / lambda^2), past 1.5 standard errors:
// 0.0088 and 0.0139 px (past 1: 0.0089 and 0.0137, with 32 % of straight
// targets fitted twice; past 2: 0.0086 and 0.0152), all with a bend floor
// of 0.003 px.
double shrunk_radial_term(const LineFits &f) {
  return f.radial_lambda * (1 - f.radial_sigma * f.radial_sigma /
                                    (f.radial_lambda * f.radial_lambda));
}

constexpr double kRadialTermSigmas = 1.5;
// The vertices' homography residual with the term may exceed the straight
// fit's by this (px), the residual's own noise: on the distorted class
// 0.0149 px vertex RMS with none, 0.0139 with this (bend floor 0.003 px);
// the shadow-bent targets of test_robustness are the same with either.
constexpr double kRadialTermRmsSlackPx = 0.01;
// A bend under this (px) is not corrected. With 0.003 or 0.005 px, on the
// noise-free cell (whose residuals are the model's own error, not noise)
// a term passed on a straight target and moved it by 0.003 px; the
// distorted class is 0.0146 px with this, 0.0139 with 0.003 px.
constexpr double kRadialTermMinBendPx = 0.01;

} // namespace

bool refine_verified(VerifiedTarget &t, const TargetGeometry &g,
                     const LinearImage &img, const DetectorOptions &o,
                     DetectorRejection &why) {
  // Only with no lens at all: a calibration without distortion says the
  // edges are straight.
  const bool radial = o.target_radial_term && !o.camera && !o.lens;
  const EdgeFitRadialProbe probe = radial_probe(img.frame);
  LineFits fits;
  fits.lines = t.lines;
  refine_from_pixels(t.H, g, img, o, fits, radial ? &probe : nullptr);
  VerifiedTarget straight = t;
  bool refitted = false;
  const bool straight_passes =
      adopt_refined(straight, g, img, o, fits, why, refitted);
  if (radial &&
      std::abs(fits.radial_lambda) > kRadialTermSigmas * fits.radial_sigma) {
    const double lambda = shrunk_radial_term(fits);
    DetectorRejection why_curved{};
    VerifiedTarget curved = t;
    // The term must also fit the eight vertices about as well: a shadow
    // boundary beside an edge bends it too, and a term fitted to that bend
    // moved the palest id's vertices by 0.45 px instead of 0.18
    // (test_robustness).
    if (fits.radial_bend_px * lambda / fits.radial_lambda >
            kRadialTermMinBendPx &&
        refine_with_radial_term(curved, g, img, o, fits, lambda, why_curved) &&
        (!straight_passes ||
         curved.homography_rms_px <
             straight.homography_rms_px + kRadialTermRmsSlackPx)) {
      t = std::move(curved);
      return true;
    }
  }
  if (straight_passes)
    t = std::move(straight);
  return straight_passes;
}

} // namespace poscom
