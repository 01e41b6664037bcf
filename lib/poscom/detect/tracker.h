// Tracking across the frames of one video stream: each target found in the
// previous frame is looked for only where constant velocity puts it, by the
// same detector run on a view (cv::Mat ROI, no copy) of that region. The
// coarse search, fine search, verification and identification are those of
// a full detection, so a tracked target is exactly as trustworthy as a
// detected one: its id is read from scratch in every frame, never carried
// over. A full detection of the frame runs every full_scan_period frames
// (targets entering the view are found there) and at once in a frame where
// a tracked target is not found in its region.
//
// A crop gives the same answer as the full frame (static targets: vertices
// equal within 1e-9 px, tests/detect/test_tracker.cpp): regions start on
// the coarse search's scan-line grid and on the trace mask's 4 px cells, and
// cover the whole card with the detector's probe reach; with a camera or
// lens in the options the edges are corrected at their frame position
// (crop_lens.h).
//
// Not thread-safe: one Tracker per camera stream. reset() on anything that
// breaks the motion (a discontinuity, a caps change, a flush seek).
#pragma once

#include "poscom/detect/detector.h"

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace poscom {

struct TrackerOptions {
  /// A full detection every this many frames (1: every frame, no
  /// tracking). Bounds the delay before a target entering the view is
  /// found; on photographs a full frame costs ~25x a tracked one.
  int full_scan_period = 10;
  /// Each target is first looked for where constant velocity puts it, in
  /// a region this much (px) larger than what the detector reads of it;
  /// most are found there (the sequence of poscom-bench --video: 99 %).
  double predicted_margin_px = 8.0;
  /// Those not found there are looked for again in a region that covers
  /// this much more image motion (px per frame) than predicted: a new
  /// track has no velocity yet, so this is also the largest motion it
  /// survives in its second frame.
  double max_motion_px = 30.0;
  /// In-plane rotation (deg per frame) likewise: each vertex may move
  /// r * angle more (r its distance from the target centre).
  double max_rotation_deg = 5.0;
  /// Run a full detection in the frame where a tracked target is not found
  /// in its region (and is not predicted to have left the view), so it is
  /// re-acquired at once if it is anywhere in view.
  bool full_scan_on_loss = true;
  /// Between full scans, detect also where the frame changed and no
  /// tracked target explains the change (change_watch.h): a target
  /// entering a still scene is found within a frame or two of being fully
  /// in view instead of at the next full scan. A target that creeps in
  /// (under ~3 px per frame) changes too little and waits for the scan.
  bool watch_changes = true;
  /// The changed regions are skipped (left to the full scan) when they
  /// cover more than this fraction of the frame: a moving camera, a light
  /// switched on. One entering card is ~5 % of a 1280x1024 frame.
  double max_watch_area_fraction = 0.1;
};

struct TrackerStats {
  /// Why the frame was detected in full (none: tracked only).
  /// kChange: the frame changed over more than max_watch_area_fraction
  /// and no track was found in it (a lens uncovered, a light switched on).
  enum class FullScan { kNone, kFirst, kPeriod, kLoss, kChange };
  FullScan full_scan = FullScan::kNone;
  /// Tracks carried into the frame (targets of the previous frame).
  int tracked = 0;
  /// Of those, found again in their regions.
  int found_in_region = 0;
  /// Tracks not found in their regions although predicted in view (each
  /// starts a full scan when full_scan_on_loss).
  int lost = 0;
  /// Lost tracks found again by the full scan of the same frame.
  int reacquired = 0;
  /// Tracks predicted out of view and not found: dropped without a scan.
  int left_view = 0;
  /// Targets of the frame no track had (a full scan's newcomers, or a
  /// target found inside another's region).
  int new_targets = 0;
  /// Tracked targets whose id (or kind) differs from the previous frame's
  /// at the same place: read from scratch, as always.
  int id_changes = 0;
  /// Detector runs on the tracks' regions (after merging overlaps), those
  /// of them with the full motion bounds (targets not found where
  /// predicted), and the area of all regions (also the watched ones) as a
  /// fraction of the frame.
  int regions = 0;
  int wide_regions = 0;
  /// Regions detected because the frame changed there (watch_changes),
  /// or none because the changes covered too much of the frame.
  int watch_regions = 0;
  bool watch_skipped = false;
  /// Time of the frame comparison alone (the regions' detection is in
  /// `detector`).
  double watch_ms = 0;
  double region_area_fraction = 0;
  /// The detector's counts and stage times summed over all its runs in
  /// the frame (regions and full scan).
  DetectorStats detector;
  double total_ms = 0;
};
const char *to_string(TrackerStats::FullScan f);

class Tracker {
public:
  /// Tracks with `detector`, which must outlive the tracker (the element's
  /// detector; it is only read, through its const interface). Throws
  /// poscom::Error for bad options.
  explicit Tracker(std::shared_ptr<const Detector> detector,
                   TrackerOptions options = {});
  /// Non-owning: `detector` must outlive the tracker.
  explicit Tracker(const Detector &detector, TrackerOptions options = {});
  ~Tracker();
  Tracker(Tracker &&) noexcept;
  Tracker &operator=(Tracker &&) noexcept;

  /// The detections of the next frame of the stream (image as for
  /// Detector::detect). evidence, when given, is in the order of the
  /// detections, as Detector::detect gives it.
  ViewDetections track(const cv::Mat &image, TrackerStats *stats = nullptr,
                       DetectionEvidence *evidence = nullptr);

  /// Forget all tracks: the next frame is detected in full.
  void reset();

  const Detector &detector() const;
  const TrackerOptions &options() const;
  /// Tracks carried to the next frame.
  int track_count() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace poscom
