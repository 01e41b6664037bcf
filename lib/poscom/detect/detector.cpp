#include "poscom/detect/detector.h"

#include "poscom/core/error.h"
#include "poscom/detect/camera_response.h"
#include "poscom/detect/coarse_search.h"
#include "poscom/detect/fine_search.h"
#include "poscom/detect/fit_coordinates.h"
#include "poscom/detect/homography.h"
#include "poscom/detect/identification.h"
#include "poscom/detect/target_graph.h"
#include "poscom/detect/verification.h"

#include <chrono>
#include <cmath>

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
  if (!(o.min_contrast > 0))
    fail("min_contrast", "must be > 0");
  if (o.min_segment_points < 3)
    fail("min_segment_points", "must be >= 3");
  if (o.max_graph_tests < 1)
    fail("max_graph_tests", "must be >= 1");
  if (o.max_hypotheses < 1)
    fail("max_hypotheses", "must be >= 1");
  if (o.camera && (o.camera->K(0, 0) <= 0 || o.camera->K(1, 1) <= 0))
    fail("camera.K", "focal lengths must be > 0");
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
  const CatalogEntry *entry = nullptr;
  double ratio = 0, score = 0;
};

bool covers(const Accepted &a, const Eigen::Vector2d &p) {
  return inside_polygon(p, &a.target.vertices_fit[0], 4) ||
         inside_polygon(p, &a.target.vertices_fit[4], 4);
}

double score_of(const VerifiedTarget &t, const DetectorOptions &o) {
  const double fit =
      1 - 0.5 * std::min(1.0, t.homography_rms_px / o.max_homography_rms_px);
  return t.photometric_agreement * fit *
         (0.5 + 0.5 * std::min(1.0, t.min_coverage));
}

// Contract output: raw pixels, deterministic half-turn labelling.
std::optional<TargetDetection> to_detection(const Accepted &a,
                                            const cv::Mat &image,
                                            const DetectorOptions &o) {
  TargetDetection d;
  d.id = a.entry->id;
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
  const bool flip = c0.x() > c1.x() || (c0.x() == c1.x() && c0.y() > c1.y());
  for (int i = 0; i < 8; ++i)
    d.vertices_px[i] = flip ? v[TargetGeometry::kHalfTurn[i]] : v[i];
  d.center_px =
      fit_to_raw(o, apply_homography(a.target.H, Eigen::Vector2d::Zero()));
  d.score = a.score;
  d.homography_rms_px = a.target.homography_rms_px;
  d.edge_points = a.target.edge_points;
  return d;
}

std::vector<EdgeSegment> fine_search_all(const LinearImage &img,
                                         const std::vector<EdgeSeed> &seeds,
                                         const DetectorOptions &o,
                                         double ratio_lo, double ratio_hi,
                                         DetectorStats &st) {
  TraceMask mask(img.width, img.height);
  std::vector<EdgeSegment> segs;
  for (const EdgeSeed &s : seeds) {
    if (mask.used(s.x, s.y)) {
      ++st.seeds_already_traced;
      continue;
    }
    const size_t before = segs.size();
    trace_edge(img, s, o, mask, segs);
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

} // namespace

Detector::Detector(Catalog catalog, DetectorOptions options)
    : catalog_(std::move(catalog)), options_(std::move(options)) {
  if (catalog_.empty())
    throw Error("detector: catalog: is empty");
  check_camera_response(options_.response);
  check_options(options_);
  lut8_ = make_linear_lut(options_.response, 255);
  lut16_ = make_linear_lut(options_.response, 65535);
}

ViewDetections Detector::detect(const cv::Mat &image,
                                DetectorStats *stats) const {
  if (image.empty())
    throw Error("detector: image: is empty");
  if (image.type() != CV_8UC1 && image.type() != CV_16UC1 &&
      image.type() != CV_8UC2)
    throw Error("detector: image: unsupported type (use CV_8UC1, CV_16UC1 or "
                "CV_8UC2 with luma in channel 0)");
  const auto t0 = Clock::now();
  DetectorStats st;
  ViewDetections out;
  out.image_width = image.cols;
  out.image_height = image.rows;
  const DetectorOptions &o = options_;
  const LinearImage img(image,
                        image.depth() == CV_8U ? lut8_.data() : lut16_.data());
  auto t = Clock::now();
  const auto seeds = coarse_search(img, o, catalog_.ratio_floor(),
                                   catalog_.ratio_ceiling(), st);
  st.coarse_ms = ms_since(t);
  t = Clock::now();
  const auto segs = fine_search_all(img, seeds, o, catalog_.ratio_floor(),
                                    catalog_.ratio_ceiling(), st);
  st.fine_ms = ms_since(t);
  t = Clock::now();
  const auto stripes = find_stripe_candidates(segs, o, &st.graph_truncated);
  st.stripe_candidates = static_cast<int>(stripes.size());
  st.graph_ms = ms_since(t);
  t = Clock::now();
  std::vector<Accepted> accepted;
  for (int i = 0;
       i < static_cast<int>(stripes.size()) && !st.hypotheses_truncated; ++i) {
    const Eigen::Vector2d c =
        0.25 * (stripes[i].corners[0] + stripes[i].corners[1] +
                stripes[i].corners[2] + stripes[i].corners[3]);
    bool dup = false;
    for (const auto &a : accepted)
      dup = dup || covers(a, c);
    if (dup) {
      st.reject(DetectorRejection::kDuplicate);
      continue;
    }
    const TargetGeometry &g = geometry_for(catalog_, stripes[i].ratio);
    std::optional<Accepted> best;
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
      a.ratio = target_ratio(vt->point_ratios);
      a.entry = identify(catalog_, a.ratio);
      if (!a.entry) {
        st.reject(DetectorRejection::kRatioUnmatched);
        continue;
      }
      a.score = score_of(*vt, o);
      a.target = std::move(*vt);
      if (!best || a.score > best->score)
        best = std::move(a);
    }
    if (best)
      accepted.push_back(std::move(*best));
  }
  for (const auto &a : accepted) {
    if (auto d = to_detection(a, image, o))
      out.targets.push_back(*d);
    else
      st.reject(DetectorRejection::kOutsideImage);
  }
  st.targets = static_cast<int>(out.targets.size());
  st.verify_ms = ms_since(t);
  st.total_ms = ms_since(t0);
  if (stats)
    *stats = st;
  return out;
}

} // namespace poscom
