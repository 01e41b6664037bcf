// Pose lines of several rigs -> fused poses of the cell, instant by
// instant (docs/fusion.md). The rigs' cameras are not synchronised: lines
// whose capture times lie within time_tolerance_ms of each other are one
// instant, and each rig's pose of a moving target is carried to the
// instant's time at the velocity of its last two lines. An instant is
// fused as soon as every rig that is publishing has reported it (or moved
// past it), or after max_wait_ms; a rig counts as publishing once heard,
// so the instants of the first max_wait_ms all wait it out. A rig that
// keeps disagreeing with the others is flagged, and cleared when it agrees
// again.
//
// The caller owns the clock: every call takes `now_utc_ns`, the wall clock
// when the line arrived (also the capture time of a line that has none).
#pragma once

#include "poscom/cell/pose_fusion.h"
#include "poscom/core/pose_line_reader.h"

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

namespace poscom {

struct FuserOptions {
  PoseFusionOptions fusion;
  /// The cell frame every rig publishes in; lines in another are counted
  /// and not fused. Empty: the first line's.
  std::string reference = "world";
  /// Lines of several rigs this close in capture time are one instant:
  /// below half the frame period of the fastest rig (8 ms at 60 fps).
  double time_tolerance_ms = 8.0;
  /// An instant waits at most this long for rigs that have not reported.
  double max_wait_ms = 50.0;
  /// A rig unheard this long is no longer waited for.
  double rig_timeout_ms = 1000.0;
  /// A line whose capture time is farther than this from its arrival
  /// (a rig's clock off, or lines a broker kept while the fuser was down)
  /// is counted and not fused.
  double max_clock_offset_ms = 1000.0;
  /// A pose is carried to the instant's time from the rig's previous line
  /// of the target when that line is at most this old.
  double max_velocity_gap_ms = 100.0;
  /// A rig is flagged after disagreeing in this many instants in a row
  /// (and cleared after as many in agreement).
  int flag_after = 3;
};

struct FusedFrame {
  int64_t frame = 0;          ///< counter of fused instants, from 0
  int64_t capture_utc_ns = 0; ///< the instant: mean capture time of its lines
  std::string reference;      ///< the cell frame all rigs publish in
  std::vector<std::string> rigs; ///< rigs with a line in this instant
  std::vector<FusedTarget> targets;
  /// From the instant's first line to its fusion (the caller's clock).
  double wait_ms = 0.0;
  /// Fused before every rig reported (max_wait_ms ran out).
  bool timed_out = false;
};

struct RigState {
  std::string rig;
  int64_t lines = 0;
  int64_t last_heard_utc_ns = 0;
  bool flagged = false;
  /// The latest disagreement: target, and how far from the others.
  int target_id = -1;
  double offset_mm = 0.0, offset_deg = 0.0;
  int disagree_run = 0, agree_run = 0;
};

struct FuserStats {
  int64_t lines = 0;           ///< lines accepted into an instant
  int64_t frames = 0;          ///< instants fused
  int64_t timed_out = 0;       ///< of them, fused after max_wait_ms
  int64_t late = 0;            ///< lines for an instant already fused
  int64_t duplicate = 0;       ///< a second line of one rig in one instant
  int64_t unnamed = 0;         ///< lines without a rig name (not fusable)
  int64_t other_reference = 0; ///< lines not in the cell frame of the others
  int64_t no_capture_time = 0; ///< lines placed at their arrival time
  int64_t clock_offset = 0;    ///< capture time too far from the arrival
  int64_t disagreements = 0;   ///< rig-target offsets beyond the limits
};

/// A rig first heard, or its flag set or cleared.
struct RigChange {
  enum class What { kHeard, kFlagged, kCleared } what;
  RigState state;
};

class PoseFuser {
public:
  explicit PoseFuser(FuserOptions opts = {});

  /// One rig's line; returns the instants it completed, in time order.
  std::vector<FusedFrame> add(const PoseLine &line, int64_t now_utc_ns);
  /// Instants whose wait ran out by `now_utc_ns`.
  std::vector<FusedFrame> poll(int64_t now_utc_ns);
  /// Every pending instant, now (end of input).
  std::vector<FusedFrame> flush();

  const FuserStats &stats() const { return stats_; }
  /// The cell frame lines are fused in.
  const std::string &reference() const { return reference_; }
  const std::map<std::string, RigState> &rigs() const { return rigs_; }
  /// Rigs first heard, and rigs whose flag changed, since the last call.
  std::vector<RigChange> take_rig_changes();

private:
  struct Instant {
    int64_t t0_ns = 0;     ///< first line's capture time
    int64_t opened_ns = 0; ///< the caller's clock at the first line
    std::map<std::string, PoseLine> lines;
  };
  struct LastPose {
    int64_t t_ns = 0;
    TargetPose pose;
  };
  /// A fused target's last rotation, which its next one is labelled by.
  struct Labelling {
    int64_t t_ns = 0;
    Eigen::Vector3d position_mm;
    Eigen::Matrix3d rotation;
  };

  Instant *instant_for(int64_t t_ns, int64_t now_ns);
  bool ready(const Instant &in, int64_t now_ns) const;
  /// Every rig publishing now has a line in `in` or a later one.
  bool complete(const Instant &in, int64_t now_ns) const;
  std::vector<FusedFrame> emit(int64_t now_ns, bool all);
  FusedFrame fuse(const Instant &in, int64_t now_ns);
  std::vector<RigPose> rig_poses(const Instant &in, int64_t t_ns, int id);
  std::vector<std::vector<RigPose>> instances(std::vector<RigPose> poses) const;
  std::optional<Eigen::Matrix3d> labelling_of(int id, const TargetPose &p,
                                              int64_t t_ns) const;
  void remember_labelling(int id, const TargetPose &p, int64_t t_ns);
  void remember_poses(const Instant &in);
  void update_flags(const FusedFrame &f);

  FuserOptions opts_;
  FuserStats stats_;
  std::string reference_;
  std::deque<Instant> pending_; ///< sorted by t0_ns
  int64_t fused_until_ns_ = INT64_MIN;
  int64_t first_line_ns_ = INT64_MIN; ///< the caller's clock
  std::map<std::string, RigState> rigs_;
  std::map<std::string, int64_t> rig_last_t_ns_;
  /// (rig, id) -> its pose in the rig's previous line (for the velocity),
  /// for ids the line held once.
  std::map<std::pair<std::string, int>, LastPose> history_;
  /// id -> the labelling of each instance of it fused lately.
  std::map<int, std::vector<Labelling>> labellings_;
  std::vector<RigChange> rig_changes_;
};

} // namespace poscom
