// A detector for a camera whose response is not given (response=auto, the
// default of the elements and tools; docs/camera-response.md): the response
// is estimated from the targets in view and kept across frames, and a
// target is named only under a response the evidence supports.
//
// Until the first frame with two or more ids in view, targets are reported
// unidentified (with their ratio). That frame fixes the response, and it is
// detected again with it, so its vertices are read in linear light too.
// After that every frame is checked against its own evidence: a target whose
// id disagrees with what the frame's targets say is reported unidentified.
// Not thread-safe: one per camera stream.
#pragma once

#include "poscom/detect/detector.h"
#include "poscom/detect/response_estimate.h"
#include "poscom/detect/tracker.h"

#include <memory>

namespace poscom {

struct AutoResponseStats {
  /// The frame's own estimate (found or why not).
  FrameResponse frame;
  /// The frame was detected twice (the response was fixed by it).
  bool second_pass = false;
  /// Targets reported unidentified because the frame's evidence named them
  /// otherwise, or contradicted the response.
  int conflicts = 0;
  /// The named pass ran through the video tracker (set_tracking), and its
  /// figures.
  bool tracked = false;
  TrackerStats tracking;
};

class AutoResponseDetector {
public:
  /// options.response is the start value (and the source of the white
  /// level); throws poscom::Error as Detector does.
  AutoResponseDetector(Catalog catalog, DetectorOptions options,
                       ResponseEstimateOptions estimate = {},
                       ResponseTrackerOptions tracker = {});

  ViewDetections detect(const cv::Mat &image, DetectorStats *stats = nullptr,
                        AutoResponseStats *auto_stats = nullptr);

  const ResponseTracker &tracker() const { return tracker_; }
  /// Forget the response evidence and the tracks (new stream, flush seek).
  void reset();
  /// Follow targets from frame to frame (tracker.h) once the response is
  /// established; nullopt: every frame in full (the default). Until then
  /// every frame is detected in full: the estimate needs the whole frame.
  void set_tracking(std::optional<TrackerOptions> options);
  /// Forget the tracks only (a discontinuity, a caps change): the response
  /// estimate stays.
  void reset_tracks();

private:
  ViewDetections detect_named(const cv::Mat &image, DetectorStats *stats,
                              AutoResponseStats &as, bool feed_tracker);
  void relinearise();
  void rebuild_video_tracker();

  Catalog catalog_;
  DetectorOptions options_;
  ResponseEstimateOptions estimate_;
  ResponseTracker tracker_;
  std::unique_ptr<Detector> deferred_; // start response, no identification
  std::unique_ptr<Detector> named_;    // the tracker's response
  std::optional<TrackerOptions> tracking_;
  std::unique_ptr<Tracker> video_tracker_; // on *named_, when tracking_
  double white_dn_ = 255;                  // of the images seen
  long frames_named_ = 0;                  // frames detected with named_
};

} // namespace poscom
