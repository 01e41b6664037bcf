#include "poscom/cell/pose_fuser.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace poscom {

namespace {

constexpr int64_t kNsPerMs = 1000000;
// Poses of one id farther apart than this are two instances of it.
constexpr double kSameTargetMm = 50.0;
// The last fused rotation of a target sets its labelling for this long.
constexpr int64_t kLabellingMemoryNs = 1000 * kNsPerMs;

int64_t ms_to_ns(double ms) { return int64_t(std::llround(ms * 1e6)); }

// The pose at `t_ns`, moving at the velocity from `prev` to `p`.
TargetPose carried(const TargetPose &p, int64_t t_p, const TargetPose &prev,
                   int64_t t_prev, int64_t t_ns) {
  const double dt = double(t_p - t_prev), ahead = double(t_ns - t_p);
  TargetPose out = p;
  Eigen::Matrix3d R_prev = prev.rotation();
  if (nearer_after_half_turn(R_prev, p.rotation()))
    R_prev = R_prev * Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const Eigen::AngleAxisd turn(p.rotation() * R_prev.transpose());
  const Eigen::Vector3d shift =
      (p.position_mm() - prev.position_mm()) * (ahead / dt);
  const Eigen::Matrix3d spin =
      Eigen::AngleAxisd(turn.angle() * ahead / dt, turn.axis())
          .toRotationMatrix();
  out.T_ref_target.translation() += shift;
  out.T_ref_target.linear() = spin * p.rotation();
  for (auto &v : out.vertices_mm)
    v = spin * (v - p.position_mm()) + p.position_mm() + shift;
  return out;
}

} // namespace

PoseFuser::PoseFuser(FuserOptions opts)
    : opts_(opts), reference_(opts_.reference) {}

std::vector<FusedFrame> PoseFuser::add(const PoseLine &line_in,
                                       int64_t now_ns) {
  if (line_in.poses.rig.empty()) {
    ++stats_.unnamed;
    return emit(now_ns, false);
  }
  if (reference_.empty())
    reference_ = line_in.poses.reference;
  if (line_in.poses.reference != reference_) {
    ++stats_.other_reference;
    return emit(now_ns, false);
  }
  PoseLine line = line_in;
  if (line.stamp.capture_utc_ns < 0) {
    ++stats_.no_capture_time;
    line.stamp.capture_utc_ns = now_ns;
  }
  // A line far from now would open an instant that holds back (future) or
  // never joins (past) the others: the rig's clock is not this PC's.
  if (std::llabs(line.stamp.capture_utc_ns - now_ns) >
      ms_to_ns(opts_.max_clock_offset_ms)) {
    ++stats_.clock_offset;
    return emit(now_ns, false);
  }
  const std::string &rig = line.poses.rig;
  if (first_line_ns_ == INT64_MIN)
    first_line_ns_ = now_ns;
  const bool new_rig = rigs_.count(rig) == 0;
  RigState &state = rigs_[rig];
  state.rig = rig;
  state.last_heard_utc_ns = now_ns;
  if (new_rig)
    rig_changes_.push_back({RigChange::What::kHeard, state});
  Instant *in = instant_for(line.stamp.capture_utc_ns, now_ns);
  if (!in) {
    ++stats_.late;
  } else if (in->lines.count(rig)) {
    ++stats_.duplicate;
  } else {
    ++stats_.lines;
    ++state.lines;
    int64_t &last_t = rig_last_t_ns_[rig];
    last_t = std::max(last_t, line.stamp.capture_utc_ns);
    in->lines.emplace(rig, std::move(line));
  }
  return emit(now_ns, false);
}

std::vector<FusedFrame> PoseFuser::poll(int64_t now_ns) {
  return emit(now_ns, false);
}

std::vector<FusedFrame> PoseFuser::flush() { return emit(0, true); }

std::vector<RigChange> PoseFuser::take_rig_changes() {
  std::vector<RigChange> out;
  out.swap(rig_changes_);
  return out;
}

PoseFuser::Instant *PoseFuser::instant_for(int64_t t_ns, int64_t now_ns) {
  const int64_t tol = ms_to_ns(opts_.time_tolerance_ms);
  if (fused_until_ns_ != INT64_MIN && t_ns <= fused_until_ns_ + tol)
    return nullptr;
  Instant *best = nullptr;
  for (Instant &in : pending_)
    if (std::llabs(in.t0_ns - t_ns) <= tol &&
        (!best || std::llabs(in.t0_ns - t_ns) < std::llabs(best->t0_ns - t_ns)))
      best = &in;
  if (best)
    return best;
  auto at = std::find_if(pending_.begin(), pending_.end(),
                         [&](const Instant &in) { return in.t0_ns > t_ns; });
  Instant fresh;
  fresh.t0_ns = t_ns;
  fresh.opened_ns = now_ns;
  return &*pending_.insert(at, std::move(fresh));
}

bool PoseFuser::ready(const Instant &in, int64_t now_ns) const {
  const int64_t wait = ms_to_ns(opts_.max_wait_ms);
  if (now_ns - in.opened_ns >= wait)
    return true;
  // Rigs are known once heard: until every rig had max_wait_ms to speak,
  // the rigs heard so far are not all of them.
  if (in.opened_ns - first_line_ns_ < wait)
    return false;
  return complete(in, now_ns);
}

bool PoseFuser::complete(const Instant &in, int64_t now_ns) const {
  const int64_t tol = ms_to_ns(opts_.time_tolerance_ms);
  const int64_t timeout = ms_to_ns(opts_.rig_timeout_ms);
  for (const auto &[name, state] : rigs_) {
    if (now_ns - state.last_heard_utc_ns > timeout || in.lines.count(name))
      continue;
    const auto last = rig_last_t_ns_.find(name);
    if (last != rig_last_t_ns_.end() && last->second > in.t0_ns + tol)
      continue; // the rig moved past this instant: it has no line for it
    return false;
  }
  return true;
}

std::vector<FusedFrame> PoseFuser::emit(int64_t now_ns, bool all) {
  std::vector<FusedFrame> out;
  while (!pending_.empty()) {
    const Instant &in = pending_.front();
    if (!all && !ready(in, now_ns))
      break;
    out.push_back(fuse(in, all ? in.opened_ns : now_ns));
    fused_until_ns_ = std::max(fused_until_ns_, in.t0_ns);
    pending_.pop_front();
  }
  return out;
}

std::vector<RigPose> PoseFuser::rig_poses(const Instant &in, int64_t t_ns,
                                          int id) {
  const int64_t gap = ms_to_ns(opts_.max_velocity_gap_ms);
  std::vector<RigPose> out;
  for (const auto &[rig, line] : in.lines) {
    const int64_t t_line = line.stamp.capture_utc_ns;
    const auto n =
        std::count_if(line.poses.targets.begin(), line.poses.targets.end(),
                      [&](const TargetPose &p) { return p.id == id; });
    for (const TargetPose &p : line.poses.targets) {
      if (p.id != id)
        continue;
      RigPose rp{rig, p};
      const auto h = history_.find({rig, id});
      // One instance of the id: its previous pose gives the velocity.
      if (n == 1 && h != history_.end()) {
        const LastPose &prev = h->second;
        // At most one step of the rig ahead or back: two lines a few us
        // apart (a duplicated frame) would otherwise extrapolate to km.
        // A jump of more than kSameTargetMm is another target, not motion.
        const int64_t step = t_line - prev.t_ns;
        if (step > 0 && step <= gap && t_ns != t_line &&
            std::llabs(t_ns - t_line) <= step &&
            (p.position_mm() - prev.pose.position_mm()).norm() < kSameTargetMm)
          rp.pose = carried(p, t_line, prev.pose, prev.t_ns, t_ns);
      }
      out.push_back(std::move(rp));
    }
  }
  return out;
}

FusedFrame PoseFuser::fuse(const Instant &in, int64_t now_ns) {
  FusedFrame f;
  f.frame = stats_.frames++;
  f.reference = reference_;
  f.wait_ms = double(now_ns - in.opened_ns) / 1e6;
  double t_sum = 0;
  std::vector<int> ids;
  for (const auto &[rig, line] : in.lines) {
    f.rigs.push_back(rig);
    t_sum += double(line.stamp.capture_utc_ns - in.t0_ns);
    for (const TargetPose &p : line.poses.targets)
      ids.push_back(p.id);
  }
  f.capture_utc_ns = in.t0_ns + int64_t(t_sum / double(in.lines.size()));
  f.timed_out = !complete(in, now_ns);
  stats_.timed_out += f.timed_out;
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (const int id : ids) {
    for (const auto &g : instances(rig_poses(in, f.capture_utc_ns, id))) {
      const auto previous = labelling_of(id, g.front().pose, f.capture_utc_ns);
      FusedTarget ft = fuse_target(g, opts_.fusion, previous);
      remember_labelling(id, ft.pose, f.capture_utc_ns);
      for (const RigOffset &o : ft.offsets)
        stats_.disagreements += o.disagrees;
      f.targets.push_back(std::move(ft));
    }
  }
  remember_poses(in);
  update_flags(f);
  return f;
}

std::vector<std::vector<RigPose>>
PoseFuser::instances(std::vector<RigPose> poses) const {
  // Each rig saw the id once: one target, however far apart the rigs put it
  // (a rig that moved must disagree, not add a second target).
  std::map<std::string, int> per_rig;
  bool several = false;
  for (const RigPose &rp : poses)
    several |= ++per_rig[rp.rig] > 1;
  if (!several)
    return {std::move(poses)};
  // Several instances of the id in one rig's view: told apart by position.
  std::vector<std::vector<RigPose>> groups;
  for (RigPose &rp : poses) {
    auto g = std::find_if(groups.begin(), groups.end(), [&](const auto &g) {
      return (g.front().pose.position_mm() - rp.pose.position_mm()).norm() <
             kSameTargetMm;
    });
    if (g == groups.end())
      groups.push_back({std::move(rp)});
    else
      g->push_back(std::move(rp));
  }
  return groups;
}

std::optional<Eigen::Matrix3d>
PoseFuser::labelling_of(int id, const TargetPose &p, int64_t t_ns) const {
  const auto it = labellings_.find(id);
  if (it == labellings_.end())
    return std::nullopt;
  const Labelling *best = nullptr;
  double best_mm = kSameTargetMm;
  for (const Labelling &l : it->second) {
    const double d = (l.position_mm - p.position_mm()).norm();
    if (t_ns - l.t_ns <= kLabellingMemoryNs && d < best_mm) {
      best = &l;
      best_mm = d;
    }
  }
  if (!best)
    return std::nullopt;
  return best->rotation;
}

void PoseFuser::remember_labelling(int id, const TargetPose &p, int64_t t_ns) {
  std::vector<Labelling> &ls = labellings_[id];
  ls.erase(std::remove_if(ls.begin(), ls.end(),
                          [&](const Labelling &l) {
                            return t_ns - l.t_ns > kLabellingMemoryNs ||
                                   (l.position_mm - p.position_mm()).norm() <
                                       kSameTargetMm;
                          }),
           ls.end());
  ls.push_back({t_ns, p.position_mm(), p.rotation()});
}

void PoseFuser::remember_poses(const Instant &in) {
  for (const auto &[rig, line] : in.lines) {
    std::map<int, int> count;
    for (const TargetPose &p : line.poses.targets)
      ++count[p.id];
    for (const TargetPose &p : line.poses.targets) {
      // Two instances of one id give no velocity of either.
      if (count[p.id] == 1)
        history_[{rig, p.id}] = {line.stamp.capture_utc_ns, p};
      else
        history_.erase({rig, p.id});
    }
  }
}

void PoseFuser::update_flags(const FusedFrame &f) {
  for (const std::string &rig : f.rigs) {
    RigState &s = rigs_[rig];
    bool shared = false, disagrees = false;
    for (const FusedTarget &t : f.targets)
      for (const RigOffset &o : t.offsets) {
        if (o.rig != rig)
          continue;
        shared = true;
        if (o.disagrees && !disagrees) {
          disagrees = true;
          s.target_id = t.pose.id;
          s.offset_mm = o.position_mm;
          s.offset_deg = o.rotation_deg;
        }
      }
    if (!shared)
      continue;
    if (disagrees) {
      s.agree_run = 0;
      if (++s.disagree_run >= opts_.flag_after && !s.flagged) {
        s.flagged = true;
        rig_changes_.push_back({RigChange::What::kFlagged, s});
      }
    } else {
      s.disagree_run = 0;
      if (++s.agree_run >= opts_.flag_after && s.flagged) {
        s.flagged = false;
        rig_changes_.push_back({RigChange::What::kCleared, s});
      }
    }
  }
}

} // namespace poscom
