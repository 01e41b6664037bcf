#include "poscom/detect/auto_response.h"

#include <cmath>
#include <limits>

namespace poscom {

namespace {

std::vector<const TargetLevels *> all_levels(const DetectionEvidence &ev) {
  std::vector<const TargetLevels *> out;
  for (const auto &l : ev.targets)
    out.push_back(&l);
  for (const auto &l : ev.unidentified)
    out.push_back(&l);
  return out;
}

// How differently two responses read the catalog's kind of ratios
// (0.15-0.8) at card levels from a quarter to nine tenths of white.
double response_disagreement(const CameraResponse &a, const CameraResponse &b,
                             double white_dn) {
  const double ba = a.black_level_dn / white_dn,
               bb = b.black_level_dn / white_dn;
  auto raw = [&](double light) {
    return ba + (1 - ba) * std::pow(light, a.gamma);
  };
  double worst = 0;
  for (double card : {0.25, 0.5, 0.9})
    for (double r : {0.15, 0.4, 0.8}) {
      const double d = raw(r * card) - bb, c = raw(card) - bb;
      const double read = d > 0 && c > 0 ? std::pow(d / c, 1 / b.gamma) : 0;
      worst = std::max(worst, std::abs(read - r));
    }
  return worst;
}

// Moves target i of d to the unidentified list.
void unname(ViewDetections &d, size_t i) {
  TargetDetection t = d.targets[i];
  t.id = -1;
  t.mark = MarkState::kNone; // unnamed: no catalog entry, no mark
  d.unidentified.push_back(t);
}

} // namespace

AutoResponseDetector::AutoResponseDetector(Catalog catalog,
                                           DetectorOptions options,
                                           ResponseEstimateOptions estimate,
                                           ResponseTrackerOptions tracker)
    : catalog_(std::move(catalog)), options_(std::move(options)),
      estimate_(estimate), tracker_(options_.response, tracker) {
  named_ = std::make_unique<Detector>(catalog_, options_);
  white_dn_ = options_.response.white_level_dn > 0
                  ? options_.response.white_level_dn
                  : 255;
  DetectorOptions d = options_;
  d.defer_identification = true;
  // Under the start response the edges need not be blurred steps in linear
  // light (a gamma or black level not yet known biases every edge of a
  // stripe the same way), so the residual is no sign of a bent edge here;
  // these targets' levels are what fixes the response.
  d.max_residual_sigmas = std::numeric_limits<double>::infinity();
  deferred_ = std::make_unique<Detector>(catalog_, d);
}

void AutoResponseDetector::reset() {
  tracker_.reset();
  relinearise();
  reset_tracks();
}

void AutoResponseDetector::reset_tracks() {
  if (video_tracker_)
    video_tracker_->reset();
}

void AutoResponseDetector::set_tracking(std::optional<TrackerOptions> options) {
  tracking_ = std::move(options);
  rebuild_video_tracker();
}

// The tracker holds a reference to *named_: rebuilt whenever named_ is.
void AutoResponseDetector::rebuild_video_tracker() {
  video_tracker_.reset();
  if (tracking_)
    video_tracker_ = std::make_unique<Tracker>(*named_, *tracking_);
}

// A new linearisation table only when the estimate reads ratios
// differently enough to matter. A linear camera's estimate is 1.000-1.003,
// which reads ratios within 0.001 of gamma 1: the detector keeps the exact
// start response and its vertices stay those of a detector told gamma 1
// (any change of the table moves a few edge points across a threshold: up
// to 0.09 px on the faintest target). Building a 16-bit table costs ~1 ms.
void AutoResponseDetector::relinearise() {
  const CameraResponse &want = tracker_.current();
  const CameraResponse &have = named_->options().response;
  const bool start =
      std::abs(have.gamma - options_.response.gamma) < 1e-12 &&
      std::abs(have.black_level_dn - options_.response.black_level_dn) < 1e-12;
  const double tolerance = start ? 0.003 : 0.0015;
  if (response_disagreement(want, have, white_dn_) <= tolerance)
    return;
  DetectorOptions o = options_;
  o.response.gamma = want.gamma;
  o.response.black_level_dn = want.black_level_dn;
  video_tracker_.reset(); // before the detector it refers to goes
  named_ = std::make_unique<Detector>(catalog_, o);
  rebuild_video_tracker();
}

ViewDetections AutoResponseDetector::detect(const cv::Mat &image,
                                            DetectorStats *stats,
                                            AutoResponseStats *auto_stats) {
  AutoResponseStats as;
  ViewDetections d;
  if (tracker_.established()) {
    d = detect_named(image, stats, as, true);
  } else {
    DetectionEvidence ev;
    d = deferred_->detect(image, stats, &ev);
    white_dn_ = ev.white_dn;
    const auto levels = all_levels(ev);
    as.frame =
        estimate_frame_response(levels, ev.white_dn, catalog_,
                                tracker_.current().black_level_dn, estimate_);
    tracker_.update(as.frame, levels, ev.white_dn);
    if (tracker_.established()) {
      relinearise();
      as.second_pass = true;
      d = detect_named(image, stats, as, false);
    }
  }
  if (auto_stats)
    *auto_stats = std::move(as);
  return d;
}

// Detection under the tracker's response, checked against the frame's own
// evidence; feeds the frame to the tracker unless it already fixed it.
ViewDetections AutoResponseDetector::detect_named(const cv::Mat &image,
                                                  DetectorStats *stats,
                                                  AutoResponseStats &as,
                                                  bool feed_tracker) {
  DetectionEvidence ev;
  ViewDetections d;
  if (video_tracker_) {
    d = video_tracker_->track(image, &as.tracking, &ev);
    as.tracked = true;
    if (stats)
      *stats = as.tracking.detector;
  } else {
    d = named_->detect(image, stats, &ev);
  }
  const auto levels = all_levels(ev);
  // The black level is searched again every 10th frame; in between the
  // frame is checked at the kept one: auto costs 1.1-1.2x a given response
  // on the plain cell (2 ms frames), 1.2-1.45x when every frame searched.
  ResponseEstimateOptions eo = estimate_;
  eo.search_black = estimate_.search_black && frames_named_++ % 10 == 0;
  const FrameResponse fr = estimate_frame_response(
      levels, ev.white_dn, catalog_, tracker_.current().black_level_dn, eo);
  const bool contradicts =
      fr.found && !tracker_.agrees(fr, levels, ev.white_dn);
  std::vector<TargetDetection> kept;
  for (size_t i = 0; i < d.targets.size(); ++i) {
    const int said = fr.ids[i];
    if (contradicts || (said >= 0 && said != d.targets[i].id)) {
      unname(d, i);
      ++as.conflicts;
    } else {
      kept.push_back(d.targets[i]);
    }
  }
  d.targets = std::move(kept);
  if (feed_tracker) {
    as.frame = fr;
    if (fr.found)
      tracker_.update(fr, levels, ev.white_dn);
    else if (d.targets.empty() && d.unidentified.size() >= 2)
      tracker_.note_contradiction(); // nothing fits the response any more
    relinearise();
  }
  return d;
}

} // namespace poscom
