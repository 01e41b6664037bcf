// The camera response from the targets in view (docs/camera-response.md,
// "Automatic response"). The catalog's ratios are known, so targets of
// different ids fix the response: under value = black + (white - black) *
// light^gamma the ratio read from raw side levels d, b is
// ((d - black) / (b - black))^(1 / gamma) and the white level cancels. Two
// ids give the gamma at a known black level, three give both.
//
// A response is only accepted when one assignment of ids explains the
// targets best: a frame whose targets fit two different assignments equally
// well (two targets can often be read as two other ids under another gamma)
// gives no estimate, so that no id is ever named on a guess.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"

#include <deque>
#include <vector>

namespace poscom {

struct ResponseEstimateOptions {
  /// Gammas considered: 0.45 is a camera in video mode, 1 a linear one.
  double gamma_min = 0.3, gamma_max = 1.6;
  /// Black levels considered, as a fraction of the white level (0.08 is
  /// 20 DN of 255).
  double black_max = 0.08;
  /// A target fits an id under a response when the ratio read through it
  /// is this close to the id's ratio. The rendered and printed ratios of the
  /// tests are exact to 0.003; the catalog's own tolerance (0.03) is wider
  /// than the gaps that separate one assignment from another.
  double match_tolerance = 0.012;
  /// Search the black level too (with three ids); without, the black level
  /// stays at the prior: a check of a known response costs a fifth.
  bool search_black = true;
};

/// One frame's evidence.
struct FrameResponse {
  bool found = false;
  /// Why not found: "no-targets", "one-id", "ambiguous".
  const char *reason = "no-targets";
  /// gamma and black_level_dn estimated; white_level_dn as the evidence's.
  CameraResponse response;
  /// Per target of the evidence, the id it fits under `response`, or -1.
  std::vector<int> ids;
  int distinct_ids = 0;
  /// RMS (ratio units) of the fitted targets against their ids.
  double rms_ratio = 0;
};

/// Estimate the response from the side levels of verified targets (raw DN,
/// relative to white_dn). With fewer than three distinct ids the black
/// level stays at black_prior_dn.
FrameResponse
estimate_frame_response(const std::vector<const TargetLevels *> &targets,
                        double white_dn, const Catalog &catalog,
                        double black_prior_dn,
                        const ResponseEstimateOptions &options = {});

/// Largest difference between the ratios two responses read from the same
/// targets (ratio units): how much two estimates disagree where it matters.
/// Gamma and black level trade off against each other over the levels of a
/// frame, so their separate differences overstate it.
double ratio_disagreement(const std::vector<const TargetLevels *> &targets,
                          double white_dn, const CameraResponse &a,
                          const CameraResponse &b);

struct ResponseTrackerOptions {
  /// The estimate is the median of the last frames that agreed with it:
  /// one odd frame never moves it.
  int window_frames = 15;
  /// A frame agrees when the ratios its estimate reads from its targets
  /// are this close to those the current estimate reads.
  double agree_ratio = 0.012;
  /// Consecutive disagreeing frames after which the camera is taken to
  /// have changed and the estimate starts again from them.
  int change_frames = 5;
};

/// The response estimate kept across the frames of one camera.
class ResponseTracker {
public:
  explicit ResponseTracker(CameraResponse start,
                           ResponseTrackerOptions options = {});

  /// Feed a frame's estimate with the targets it came from (frames without
  /// one count as neither agreeing nor disagreeing).
  void update(const FrameResponse &frame,
              const std::vector<const TargetLevels *> &targets,
              double white_dn);
  /// A frame that contradicts the response without an estimate of its own
  /// (its targets fit no id any more): counts toward a change.
  void note_contradiction();
  bool agrees(const FrameResponse &frame,
              const std::vector<const TargetLevels *> &targets,
              double white_dn) const;
  bool established() const { return !window_.empty(); }
  /// The estimate, or the start response before any evidence.
  const CameraResponse &current() const { return current_; }
  int frames_used() const { return frames_used_; }
  /// Forget the evidence (new stream, camera settings changed).
  void reset();

private:
  void recompute();

  CameraResponse start_, current_;
  ResponseTrackerOptions options_;
  std::deque<CameraResponse> window_;
  int disagreeing_ = 0;
  int frames_used_ = 0;
};

} // namespace poscom
