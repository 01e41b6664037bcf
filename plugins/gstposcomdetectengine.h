// What poscomdetect runs: the detector (and tracker) of one configuration,
// built from the element's properties, and one frame through it. The
// element (gstposcomdetect.cpp) holds the GStreamer side.
#pragma once

#include "gstposcomcommon.h"
#include "gstposcomdetect.h"
#include "poscom/detect/auto_response.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/tracker.h"

#include <atomic>
#include <memory>
#include <opencv2/core.hpp>

namespace poscom::gstelement {

// The detector of one configuration. response=auto: the response
// estimate lives in `automatic` and changes with every frame; only the
// streaming thread calls it (one buffer at a time), and a property change
// builds a new engine (the estimate starts again).
struct DetectEngine {
  std::shared_ptr<const poscom::Detector> fixed;
  std::unique_ptr<poscom::AutoResponseDetector> automatic;
  /// tracking=true with a fixed response (auto tracks inside `automatic`).
  std::unique_ptr<poscom::Tracker> tracker;
  const poscom::DetectorOptions &options() const { return fixed->options(); }
};

/// Targets found, and of them refined with their own radial term, since
/// the last start; whether the lens hint was posted.
struct LensHint {
  guint64 targets = 0, curved = 0;
  bool posted = false;
};

} // namespace poscom::gstelement

struct _GstPoscomDetectState
    : poscom::gstelement::EngineState<poscom::gstelement::DetectEngine> {
  /// Pixels of the negotiated frame (0 before caps): sizes the automatic
  /// latency budget. Under the object lock.
  guint64 frame_px = 0;
  /// The caps say limited-range luma (16-235): the camera response's black
  /// and white levels are mapped onto that range. Under the object lock.
  bool limited_range = false;
  /// Monotonic time (us) of the last exposure warning; streaming thread.
  gint64 last_exposure_warning_us = 0;
  /// The lens hint's counts since the last start; streaming thread.
  poscom::gstelement::LensHint lens_hint;
  /// A flush, a new stream or new caps broke the motion: the streaming
  /// thread forgets the tracks before its next frame.
  std::atomic<bool> reset_tracks{false};
};

namespace poscom::gstelement {

/// The engine of the element's current properties; throws poscom::Error
/// naming the file and the problem. Takes the object lock.
std::shared_ptr<const DetectEngine> build_detector(GstPoscomDetect *self);

/// What one frame gave.
struct FrameResult {
  poscom::ViewDetections detections;
  poscom::DetectorStats stats;
  /// Why the frame was searched in full (TrackerStats::FullScan's names),
  /// or "untracked" (tracking off, or response=auto not yet established).
  const char *full_scan = "untracked";
  /// Only the tracks' regions were searched.
  bool tracked_only = false;
};

/// One frame through the engine; `reset` first forgets the tracks (a
/// flush, new caps, a DISCONT buffer). The streaming thread only.
FrameResult detect_frame(const DetectEngine &det, const cv::Mat &image,
                         bool reset);

} // namespace poscom::gstelement
