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
  /// Forget the response evidence (new stream, flush seek).
  void reset();

private:
  ViewDetections detect_named(const cv::Mat &image, DetectorStats *stats,
                              AutoResponseStats &as, bool feed_tracker);
  void relinearise();

  Catalog catalog_;
  DetectorOptions options_;
  ResponseEstimateOptions estimate_;
  ResponseTracker tracker_;
  std::unique_ptr<Detector> deferred_; // start response, no identification
  std::unique_ptr<Detector> named_;    // the tracker's response
  double white_dn_ = 255;              // of the images seen
  long frames_named_ = 0;              // frames detected with named_
};

} // namespace poscom
