// Labelling continuity over time. The plain two-stripe target looks the
// same after a half turn about its normal, so each frame's pose has two
// answers; the Locator picks one by a fixed rule, which jumps by 180 deg
// when the target's x axis turns through the rule's boundary. In a stream a
// target followed from frame to frame keeps the labelling it had: of T and
// T * Rz(180 deg) the one nearer the previous frame's rotation is published,
// and its `symmetry` says "continued:<rule it started with>". A target that
// is lost for longer than max_gap_frames, or a reset (flush seek, new
// stream), starts again from the rule. A "marked" pose (a marked target
// whose mark was read, locator.h) is published as it is and sets the
// track's labelling: frames where the mark is hidden then continue it
// ("continued:marked").
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/pose.h"

#include <cstdint>
#include <string>
#include <vector>

namespace poscom {

struct ContinuityOptions {
  /// A target unseen for more frames than this starts afresh from the rule
  /// (at 30 fps, 5 frames are 0.17 s: a target that turned by more than the
  /// 90 deg that makes the two answers equally near is not likely then).
  int max_gap_frames = 5;
  /// Nearest-pose association of targets with the same id: a pose farther
  /// than this from every track of its id starts a new track (mm). Two
  /// instances of one id are told apart by position.
  double max_jump_mm = 100.0;
};

struct ContinuityStats {
  int continued = 0; ///< poses that kept a previous labelling
  int started = 0;   ///< poses that started a track (the rule applied)
  int turned = 0;    ///< continued poses whose rule answer was half-turned
  int marked = 0;    ///< "marked" poses, published as the mark gave them
};

/// T * Rz(180 deg), the vertices relabelled to match and the thesis angle
/// recomputed from the model geometry `g`.
void half_turn_pose(TargetPose &p, const TargetGeometry &g);

class PoseContinuity {
public:
  explicit PoseContinuity(Catalog catalog, ContinuityOptions opts = {});

  /// Applies continuity to one frame's poses, in frame order. A change of
  /// reference frame starts every track afresh.
  void apply(FramePoses &poses, ContinuityStats *stats = nullptr);
  /// Forgets every track (flush seek, a new stream, a caps change).
  void reset();

private:
  struct Track {
    int id = -1;
    TargetPose last;
    std::string first_rule;
    int64_t last_frame = 0;
    bool seen = false; ///< matched in the current frame
  };
  const TargetGeometry &geometry(int id) const;
  Track *nearest_track(const TargetPose &p);
  void follow(Track &t, TargetPose &p, ContinuityStats &st) const;

  Catalog catalog_;
  ContinuityOptions opts_;
  std::vector<Track> tracks_;
  std::string reference_;
  int64_t frame_ = 0;
};

} // namespace poscom
