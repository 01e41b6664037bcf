#include "poscom/detect/detector.h"

#include "poscom/core/error.h"
#include "poscom/detect/camera_response.h"
#include "poscom/detect/coarse_search.h"
#include "poscom/detect/fine_search.h"
#include "poscom/detect/fit_coordinates.h"
#include "poscom/detect/homography.h"
#include "poscom/detect/identification.h"
#include "poscom/detect/target_graph.h"
#include "poscom/detect/target_mark.h"
#include "poscom/detect/verification.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace poscom {

const char *to_string(DetectorRejection r) {
  switch (r) {
  case DetectorRejection::kMissingEdge:
    return "missing-edge";
  case DetectorRejection::kBadGeometry:
    return "bad-geometry";
  case DetectorRejection::kHomographyResidual:
    return "homography-residual";
  case DetectorRejection::kPhotometric:
    return "photometric";
  case DetectorRejection::kRatioUnmatched:
    return "ratio-unmatched";
  case DetectorRejection::kSaturated:
    return "saturated";
  case DetectorRejection::kDuplicate:
    return "duplicate";
  case DetectorRejection::kOutsideImage:
    return "outside-image";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

// A clipped card's six edges give at least this many saturated seeds (two
// scan lines each); fewer are stray bright edges.
constexpr int kMinSaturatedSeeds = 6;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void check_options(const DetectorOptions &o) {
  auto fail = [](const char *field, const char *problem) {
    throw Error(std::string("detector options: ") + field + ": " + problem);
  };
  if (o.scan_spacing_px < 1)
    fail("scan_spacing_px", "must be >= 1");
  if (o.gradient_window_px < 1)
    fail("gradient_window_px", "must be >= 1");
  if (o.probe_offset_px < 2)
    fail("probe_offset_px", "must be >= 2");
  if (!(o.edge_halfwidth_px >= 1 && o.edge_halfwidth_px <= 10))
    fail("edge_halfwidth_px", "must be in [1, 10]");
  if (!(o.integration_halfwidth_px >= 0.5 && o.integration_halfwidth_px <= 10))
    fail("integration_halfwidth_px", "must be in [0.5, 10]");
  if (!(o.residual_floor_px >= 0))
    fail("residual_floor_px", "must be >= 0");
  if (!(o.max_residual_sigmas > 0))
    fail("max_residual_sigmas", "must be > 0");
  if (!(o.min_contrast > 0))
    fail("min_contrast", "must be > 0");
  if (o.min_segment_points < 3)
    fail("min_segment_points", "must be >= 3");
  if (!(o.max_stripe_span_px >= 0))
    fail("max_stripe_span_px", "must be >= 0 (0: from the image size)");
  if (o.max_graph_tests < 1)
    fail("max_graph_tests", "must be >= 1");
  if (o.max_hypotheses < 1)
    fail("max_hypotheses", "must be >= 1");
  if (!(o.mark_max_ratio > 0 && o.mark_max_ratio < o.mark_min_plain_ratio &&
        o.mark_min_plain_ratio <= 1))
    fail("mark_max_ratio",
         "must be in (0, mark_min_plain_ratio), which is <= 1");
  if (o.camera && (o.camera->K(0, 0) <= 0 || o.camera->K(1, 1) <= 0))
    fail("camera.K", "focal lengths must be > 0");
  if (o.threads < 1 || o.threads > 64)
    fail("threads", "must be in [1, 64]");
}

// Geometry of the catalog entry nearest in ratio (all entries usually share
// one geometry).
const TargetGeometry &geometry_for(const Catalog &c, double ratio) {
  const CatalogEntry *best = &c.entries().front();
  for (const auto &e : c.entries())
    if (std::abs(e.ratio - ratio) < std::abs(best->ratio - ratio))
      best = &e;
  return best->geometry;
}

bool inside_polygon(const Eigen::Vector2d &p, const Eigen::Vector2d *q, int n) {
  bool in = false;
  for (int i = 0, j = n - 1; i < n; j = i++)
    if ((q[i].y() > p.y()) != (q[j].y() > p.y()) &&
        p.x() <
            (q[j].x() - q[i].x()) * (p.y() - q[i].y()) / (q[j].y() - q[i].y()) +
                q[i].x())
      in = !in;
  return in;
}

struct Accepted {
  VerifiedTarget target;
  const TargetGeometry *geometry = nullptr;
  const CatalogEntry *entry = nullptr; // nullptr: unidentified
  double ratio = 0, score = 0;
};

bool covers(const Accepted &a, const Eigen::Vector2d &p) {
  return inside_polygon(p, &a.target.vertices_fit[0], 4) ||
         inside_polygon(p, &a.target.vertices_fit[4], 4);
}

// The homography residual at which the score's fit term is halved.
constexpr double kScoreResidualPx = 0.35;

double score_of(const VerifiedTarget &t) {
  const double fit =
      1 - 0.5 * std::min(1.0, t.homography_rms_px / kScoreResidualPx);
  return t.photometric_agreement * fit *
         (0.5 + 0.5 * std::min(1.0, t.min_coverage));
}

// Contract output: raw pixels; the labelling the mark gives, else the
// deterministic half-turn rule (`img` null: no mark is read).
std::optional<TargetDetection> to_detection(const Accepted &a,
                                            const cv::Mat &image,
                                            const LinearImage *img,
                                            const DetectorOptions &o) {
  TargetDetection d;
  d.id = a.entry ? a.entry->id : -1;
  d.ratio = a.ratio;
  std::array<Eigen::Vector2d, 8> v;
  for (int i = 0; i < 8; ++i) {
    v[i] = fit_to_raw(o, a.target.vertices_fit[i]);
    if (!(v[i].x() >= -0.5 && v[i].y() >= -0.5 &&
          v[i].x() <= image.cols - 0.5 && v[i].y() <= image.rows - 0.5))
      return std::nullopt;
  }
  const Eigen::Vector2d c0 = 0.25 * (v[0] + v[1] + v[2] + v[3]);
  const Eigen::Vector2d c1 = 0.25 * (v[4] + v[5] + v[6] + v[7]);
  const MarkReading mark =
      a.entry && img ? read_mark(*img, o, a.target.H, *a.entry) : MarkReading{};
  d.mark = mark.state;
  const bool flip =
      mark.state == MarkState::kFound
          ? mark.half_turn
          : c0.x() > c1.x() || (c0.x() == c1.x() && c0.y() > c1.y());
  for (int i = 0; i < 8; ++i)
    d.vertices_px[i] = flip ? v[TargetGeometry::kHalfTurn[i]] : v[i];
  d.center_px =
      fit_to_raw(o, apply_homography(a.target.H, Eigen::Vector2d::Zero()));
  d.score = a.score;
  d.homography_rms_px = a.target.homography_rms_px;
  d.edge_points = a.target.edge_points;
  return d;
}

// The verified hypotheses built on stripe i, best first: those named by
// the catalog by score, then the unnamed ones (no entry fits their ratio,
// or identification is deferred). The edge model fit, which decides, is
// run on them in that order after (refine_choice).
std::vector<Accepted> verify_stripe(const Catalog &catalog,
                                    const DetectorOptions &o,
                                    const std::vector<StripeCandidate> &stripes,
                                    int i, const std::vector<EdgeSegment> &segs,
                                    const LinearImage &img, DetectorStats &st) {
  const TargetGeometry &g = geometry_for(catalog, stripes[i].ratio);
  std::vector<Accepted> ranked;
  for (const auto &h : stripe_hypotheses(stripes[i], i, g)) {
    if (st.hypotheses >= o.max_hypotheses) {
      st.hypotheses_truncated = true;
      break;
    }
    ++st.hypotheses;
    if (!quick_photometric_check(h, g, img, o)) {
      ++st.quick_rejected;
      continue;
    }
    DetectorRejection why{};
    auto vt = verify_hypothesis(h, g, segs, img, o, why);
    if (!vt) {
      st.reject(why);
      continue;
    }
    Accepted a;
    a.geometry = &g;
    a.ratio = target_ratio(vt->point_ratios);
    a.entry = o.defer_identification ? nullptr : identify(catalog, a.ratio);
    a.score = score_of(*vt);
    a.target = std::move(*vt);
    ranked.push_back(std::move(a));
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const Accepted &x, const Accepted &y) {
                     if ((x.entry != nullptr) != (y.entry != nullptr))
                       return x.entry != nullptr;
                     return x.score > y.score;
                   });
  return ranked;
}

// A stripe's target: the first of its ranked hypotheses that passes the
// checks again after the edge model fit (refine_verified), without the
// fit when it is off. nullopt when none does (`why` of the last).
std::optional<Accepted> refine_choice(const DetectorOptions &o,
                                      const LinearImage &img,
                                      std::vector<Accepted> &ranked,
                                      DetectorRejection &why) {
  for (Accepted &a : ranked) {
    if (o.edge_model_fit &&
        !refine_verified(a.target, *a.geometry, img, o, why))
      continue;
    a.score = score_of(a.target);
    return std::move(a);
  }
  return std::nullopt;
}

// Back from linear to raw values through the response the levels were
// read with.
TargetLevels raw_levels(const CameraResponse &r, double white_dn,
                        const VerifiedTarget &t) {
  const double span = white_dn - r.black_level_dn;
  auto raw = [&](float linear) {
    return static_cast<float>(r.black_level_dn +
                              span * std::pow(linear, r.gamma));
  };
  TargetLevels l;
  l.dark_dn.reserve(t.point_dark.size());
  l.bright_dn.reserve(t.point_bright.size());
  for (size_t k = 0; k < t.point_dark.size(); ++k) {
    l.dark_dn.push_back(raw(t.point_dark[k]));
    l.bright_dn.push_back(raw(t.point_bright[k]));
  }
  return l;
}

// The ratio span the searches keep. An unknown response: gamma 0.3-1.6 and
// black levels to 8 % of full scale carry the thesis catalog's 0.116-0.846
// to 0.046-0.95.
std::pair<double, double> ratio_span(const Catalog &catalog,
                                     const DetectorOptions &o) {
  if (o.defer_identification)
    return {0.04, 0.95};
  return {catalog.ratio_floor(), catalog.ratio_ceiling()};
}

// What one stripe's verification and choice counted, added to the
// frame's.
void add_stripe_stats(DetectorStats &st, const DetectorStats &s) {
  st.hypotheses += s.hypotheses;
  st.quick_rejected += s.quick_rejected;
  st.hypotheses_truncated = st.hypotheses_truncated || s.hypotheses_truncated;
  for (int r = 0; r < kDetectorRejectionCount; ++r)
    st.rejections[r] += s.rejections[r];
}

// The centre of stripe i's corners: inside a target chosen from an
// earlier stripe, the stripe is that target's other one.
bool inside_chosen(const StripeCandidate &s,
                   const std::vector<Accepted> &chosen) {
  const Eigen::Vector2d c =
      0.25 * (s.corners[0] + s.corners[1] + s.corners[2] + s.corners[3]);
  for (const Accepted &a : chosen)
    if (covers(a, c))
      return true;
  return false;
}

// A stripe's target from its ranked hypotheses: the first to pass the edge
// model fit's checks. A stripe none of whose hypotheses passes them counts
// once (the last one's reason), and so does a chosen target whose ratio no
// catalog entry fits; hypotheses ranked after the chosen one are not
// looked at again.
std::optional<Accepted> stripe_target(const DetectorOptions &o,
                                      const LinearImage &img,
                                      std::vector<Accepted> &ranked,
                                      DetectorStats &st) {
  if (ranked.empty())
    return std::nullopt;
  DetectorRejection why{};
  std::optional<Accepted> a = refine_choice(o, img, ranked, why);
  if (!a)
    st.reject(why);
  else if (!a->entry && !o.defer_identification)
    st.reject(DetectorRejection::kRatioUnmatched);
  return a;
}

// One thread: each stripe in order, skipped when inside a target already
// chosen (the same target found from its other stripe).
std::vector<Accepted>
choose_in_order(const Catalog &catalog, const DetectorOptions &o,
                const std::vector<StripeCandidate> &stripes,
                const std::vector<EdgeSegment> &segs, const LinearImage &img,
                DetectorStats &st) {
  std::vector<Accepted> chosen;
  for (int i = 0;
       i < static_cast<int>(stripes.size()) && !st.hypotheses_truncated; ++i) {
    if (inside_chosen(stripes[i], chosen)) {
      st.reject(DetectorRejection::kDuplicate);
      continue;
    }
    std::vector<Accepted> ranked =
        verify_stripe(catalog, o, stripes, i, segs, img, st);
    if (auto a = stripe_target(o, img, ranked, st))
      chosen.push_back(std::move(*a));
  }
  return chosen;
}

// What the pool worked out for one stripe ahead of the pass in order.
struct StripeAhead {
  std::vector<Accepted> ranked;
  DetectorStats stats; // verify_stripe's and stripe_target's counts
  bool refined = false;
  std::optional<Accepted> target;
};

// The same choice on the pool's threads, in three steps: every stripe's
// hypotheses verified at once; the edge model fit, at once, of the stripes
// whose best unrefined hypothesis no earlier one covers (the fit is 40 %
// of a detection; the other stripes, 7 of 23 on the plain cell, are the
// same targets' second stripes); then the pass in order with the refitted
// targets, which fits a stripe the guess left out, should one be needed.
// The targets and counts are choose_in_order's. Declined (nullopt) when
// the pool is busy, or when the hypothesis budget could end inside the
// frame (4 per stripe at most), so that it bounds the work here too.
std::optional<std::vector<Accepted>>
choose_ahead(const Catalog &catalog, const DetectorOptions &o,
             const WorkerPool &pool,
             const std::vector<StripeCandidate> &stripes,
             const std::vector<EdgeSegment> &segs, const LinearImage &img,
             DetectorStats &st) {
  const int n = static_cast<int>(stripes.size());
  if (pool.threads() < 2 || n < 2 ||
      st.hypotheses + long(kStripeHypotheses) * n > o.max_hypotheses)
    return std::nullopt;
  std::vector<StripeAhead> w(n);
  if (!pool.try_run(n, [&](int i) {
        w[i].ranked =
            verify_stripe(catalog, o, stripes, i, segs, img, w[i].stats);
      }))
    return std::nullopt;
  std::vector<int> fit;
  std::vector<Accepted> guess;
  for (int i = 0; i < n; ++i)
    if (!w[i].ranked.empty() && !inside_chosen(stripes[i], guess)) {
      guess.push_back(w[i].ranked.front());
      fit.push_back(i);
    }
  auto refine = [&](int i) {
    w[i].target = stripe_target(o, img, w[i].ranked, w[i].stats);
    w[i].refined = true;
  };
  pool.run(static_cast<int>(fit.size()), [&](int k) { refine(fit[k]); });
  std::vector<Accepted> chosen;
  for (int i = 0; i < n; ++i) {
    if (inside_chosen(stripes[i], chosen)) {
      st.reject(DetectorRejection::kDuplicate);
      continue;
    }
    if (!w[i].refined)
      refine(i);
    add_stripe_stats(st, w[i].stats);
    if (w[i].target)
      chosen.push_back(std::move(*w[i].target));
  }
  return chosen;
}

// Fine search, target graph and verification from the coarse search's
// seeds: the targets, named by the catalog unless identification is
// deferred.
std::vector<Accepted>
targets_from_seeds(const Catalog &catalog, const DetectorOptions &o,
                   const WorkerPool &pool, const LinearImage &img,
                   const std::vector<EdgeSeed> &seeds, DetectorStats &st) {
  const auto [ratio_lo, ratio_hi] = ratio_span(catalog, o);
  auto t = Clock::now();
  const auto segs =
      fine_search_all(img, seeds, o, ratio_lo, ratio_hi, &pool, st);
  st.fine_ms = ms_since(t);
  t = Clock::now();
  const auto stripes = find_stripe_candidates(
      segs, o, stripe_span_limit(o, img.width, img.height),
      &st.graph_truncated);
  st.stripe_candidates = static_cast<int>(stripes.size());
  st.graph_ms = ms_since(t);
  t = Clock::now();
  auto ahead = choose_ahead(catalog, o, pool, stripes, segs, img, st);
  std::vector<Accepted> accepted =
      ahead ? std::move(*ahead)
            : choose_in_order(catalog, o, stripes, segs, img, st);
  st.verify_ms = ms_since(t);
  return accepted;
}

double median_of(std::vector<float> v) {
  if (v.empty())
    return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

// Targets whose card clips: traced from the seeds of saturated edges with
// no saturation limit, kept when a third of their edge points have a
// saturated bright side and no reported target covers them. Costs time
// only where the coarse search met such edges.
std::vector<TargetDetection>
find_saturated(const Catalog &catalog, const DetectorOptions &o,
               const WorkerPool &pool, const LinearImage &img,
               const cv::Mat &image, const std::vector<EdgeSeed> &seeds,
               const std::vector<Accepted> &reported) {
  DetectorOptions so = o;
  so.saturation_level = 2.0;
  so.defer_identification = true;
  // A clipped bright side is no blurred step, so the edge model leaves a
  // residual the noise does not explain; that test is for targets to be
  // named, and these never are (gain 1.5: 0 of 42 found with it, 24
  // without).
  so.residual_floor_px = std::numeric_limits<double>::infinity();
  DetectorStats ignored;
  std::vector<TargetDetection> out;
  for (const Accepted &c :
       targets_from_seeds(catalog, so, pool, img, seeds, ignored)) {
    const auto &b = c.target.point_bright;
    const long clipped = std::count_if(
        b.begin(), b.end(), [&](float v) { return v >= o.saturation_level; });
    const Eigen::Vector2d centre =
        apply_homography(c.target.H, Eigen::Vector2d::Zero());
    bool known = false;
    for (const Accepted &r : reported)
      known = known || covers(r, centre);
    if (known || clipped * 3 < static_cast<long>(b.size()))
      continue;
    if (auto d = to_detection(c, image, nullptr, o))
      out.push_back(*d);
  }
  return out;
}

} // namespace

void DetectorStats::add(const DetectorStats &s) {
  DetectorStats &sum = *this;
  sum.scan_lines += s.scan_lines;
  sum.seeds += s.seeds;
  sum.seeds_already_traced += s.seeds_already_traced;
  sum.edge_points += s.edge_points;
  sum.segments += s.segments;
  sum.stripe_candidates += s.stripe_candidates;
  sum.hypotheses += s.hypotheses;
  sum.quick_rejected += s.quick_rejected;
  sum.graph_truncated = sum.graph_truncated || s.graph_truncated;
  sum.hypotheses_truncated = sum.hypotheses_truncated || s.hypotheses_truncated;
  for (int r = 0; r < kDetectorRejectionCount; ++r)
    sum.rejections[r] += s.rejections[r];
  sum.targets += s.targets;
  sum.saturated_targets += s.saturated_targets;
  sum.dim_targets += s.dim_targets;
  sum.curved_targets += s.curved_targets;
  sum.coarse_ms += s.coarse_ms;
  sum.fine_ms += s.fine_ms;
  sum.graph_ms += s.graph_ms;
  sum.verify_ms += s.verify_ms;
  sum.total_ms += s.total_ms;
}

Detector::Detector(Catalog catalog, DetectorOptions options)
    : catalog_(std::move(catalog)), options_(std::move(options)) {
  if (catalog_.empty())
    throw Error("detector: catalog: is empty");
  // The catalog format has light-on-dark targets, but every stage of the
  // detector looks for dark stripes: such an entry would never be found,
  // silently. Say so instead.
  for (const CatalogEntry &e : catalog_.entries())
    if (e.polarity == Polarity::kLightOnDark)
      throw Error("detector: catalog: target " + std::to_string(e.id) +
                  " is light-on-dark, which the detector does not find yet: "
                  "print it dark-on-light (poscom-target) and drop its "
                  "\"polarity\"");
  check_camera_response(options_.response);
  check_options(options_);
  pool_ = std::make_shared<const WorkerPool>(options_.threads);
  lut8_ = make_linear_lut(options_.response, 255);
  lut16_ = make_linear_lut(options_.response, 65535);
}

ViewDetections Detector::detect(const cv::Mat &image, DetectorStats *stats,
                                DetectionEvidence *evidence,
                                const FramePlacement *placement) const {
  if (image.empty())
    throw Error("detector: image: is empty");
  if (image.type() != CV_8UC1 && image.type() != CV_16UC1 &&
      image.type() != CV_8UC2)
    throw Error("detector: image: unsupported type (use CV_8UC1, CV_16UC1 or "
                "CV_8UC2 with luma in channel 0)");
  const auto t0 = Clock::now();
  const double white_dn = options_.response.white_level_dn > 0
                              ? options_.response.white_level_dn
                          : image.depth() == CV_8U ? 255.0
                                                   : 65535.0;
  if (evidence) {
    *evidence = DetectionEvidence{};
    evidence->white_dn = white_dn;
  }
  DetectorStats st;
  ViewDetections out;
  out.image_width = image.cols;
  out.image_height = image.rows;
  const DetectorOptions &o = options_;
  LinearImage img(image, image.depth() == CV_8U ? lut8_.data() : lut16_.data());
  if (placement)
    img.frame = *placement;
  const auto [ratio_lo, ratio_hi] = ratio_span(catalog_, o);
  std::vector<EdgeSeed> saturated_seeds;
  auto t = Clock::now();
  const NoiseProfile noise = estimate_noise(img);
  st.noise_dn = noise.sigma_dn;
  const auto seeds = coarse_search(
      img, o, ratio_lo, ratio_hi, st,
      o.report_saturated ? &saturated_seeds : nullptr, &noise, pool_.get());
  st.coarse_ms = ms_since(t);
  std::vector<Accepted> accepted =
      targets_from_seeds(catalog_, o, *pool_, img, seeds, st);
  t = Clock::now();
  for (const auto &a : accepted) {
    auto d = to_detection(a, image, &img, o);
    if (!d) {
      st.reject(DetectorRejection::kOutsideImage);
      continue;
    }
    (a.entry ? out.targets : out.unidentified).push_back(*d);
    if (evidence)
      (a.entry ? evidence->targets : evidence->unidentified)
          .push_back(raw_levels(o.response, white_dn, a.target));
  }
  for (const auto &a : accepted)
    st.dim_targets += median_of(a.target.point_bright) < o.dim_level;
  for (const auto &a : accepted)
    st.curved_targets += a.target.radial_term != 0;
  if (static_cast<int>(saturated_seeds.size()) >= kMinSaturatedSeeds) {
    out.saturated = find_saturated(catalog_, o, *pool_, img, image,
                                   saturated_seeds, accepted);
    st.saturated_targets = static_cast<int>(out.saturated.size());
    for (int i = 0; i < st.saturated_targets; ++i)
      st.reject(DetectorRejection::kSaturated);
  }
  st.targets = static_cast<int>(out.targets.size());
  st.verify_ms += ms_since(t);
  st.total_ms = ms_since(t0);
  if (stats)
    *stats = st;
  return out;
}

} // namespace poscom
