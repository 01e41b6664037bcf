// poscom-fuse: the pose lines of several rigs, all placed in one cell frame,
// fused into one pose per target (lib/poscom/cell/pose_fuser.h,
// docs/fusion.md). Live from an MQTT broker (the rigs' poscompublish
// topics), or from recorded files.
#include "cli_args.h"
#include "mqtt_link.h"
#include "poscom/cell/fused_lines.h"
#include "poscom/cell/pose_fuser.h"
#include "poscom/core/error.h"
#include "poscom/core/pose_line_reader.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <sys/resource.h>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-fuse",
    "[--host H] [--port P] [options] | --input FILE... [options]",
    "Fuses the poses of several rigs that publish in one cell frame (each "
    "rig placed by the world map or its calibration's world_from_left, each "
    "named with poscomlocate rig=). Lines whose capture times are within "
    "--time-tolerance-ms are one instant; each rig's pose of a moving "
    "target is carried to the instant's time. Each target seen by several "
    "rigs is combined by the poses' covariances, widened by each rig's "
    "placement uncertainty; a rig whose pose is farther than "
    "--max-disagreement-mm / -deg from the others' is left out (three or "
    "more rigs) or the pose marked inconsistent (two rigs), and a rig that "
    "keeps disagreeing is reported: moved, or miscalibrated.\n\n"
    "Live: subscribes to --topic on the broker, publishes each fused line "
    "on --out-topic (QoS --qos), each target's last fused pose, retained, "
    "on poscom/<name>/targets/<id>, and each rig's state, retained, on "
    "poscom/<name>/rigs/<rig>. Files: --input once per rig's recording "
    "(lines with capture_utc), fused lines to --out. A summary goes to "
    "stderr at the end (Ctrl-C, --count, --duration-s or the end of the "
    "files).",
    "poscom-fuse --host cell-pc --topic 'poscom/+/poses' --name fused\n"
    "poscom-fuse --input rig-a.jsonl --input rig-b.jsonl --out fused.jsonl",
    "0 done; 1 a file, a line or the broker could not be used (the message "
    "says which); 2 the command line (one line naming the option)."};

struct Args {
  std::vector<std::string> inputs;
  std::string out; ///< "" = none (live), "-" = stdout
  MqttLinkOptions mqtt;
  bool live_given = false;
  std::string topic = "poscom/+/poses";
  std::string name = "fused";
  std::string out_topic; ///< default poscom/<name>/poses
  bool retain_targets = true;
  long count = 0;        ///< stop after this many fused lines (0: never)
  double duration_s = 0; ///< stop after this long (0: never)
  FuserOptions fuser;
};

// Times up to a day (ms) and lengths up to 10 m: beyond them an option is a
// typo, and ms -> ns would overflow.
constexpr double kMaxOption = 86400000.0;

double positive(ArgReader &r, double max = kMaxOption) {
  const double v = r.number();
  if (!(v > 0 && v <= max))
    throw UsageError(r.arg() +
                     ": must be > 0 and <= " + std::to_string((long long)max));
  return v;
}

double non_negative(ArgReader &r, double max = kMaxOption) {
  const double v = r.number();
  if (!(v >= 0 && v <= max))
    throw UsageError(r.arg() +
                     ": must be >= 0 and <= " + std::to_string((long long)max));
  return v;
}

std::vector<Option> broker_options(Args &a) {
  return {
      {"--host", "H", "MQTT broker (default: localhost)",
       [&](ArgReader &r) {
         a.mqtt.host = r.value();
         a.live_given = true;
       }},
      {"--port", "P", "broker port (default: 1883)",
       [&](ArgReader &r) {
         a.mqtt.port = r.integer(1, 65535);
         a.live_given = true;
       }},
      {"--topic", "PATTERN", "the rigs' pose topics (default: poscom/+/poses)",
       [&](ArgReader &r) { a.topic = r.value(); }},
      {"--name", "NAME",
       "the fused lines' rig name and topic level (default: fused)",
       [&](ArgReader &r) {
         a.name = r.value();
         if (!rig_name_problem(a.name).empty())
           throw UsageError("--name: " + rig_name_problem(a.name));
       }},
      {"--out-topic", "TOPIC",
       "where fused lines go (default: poscom/<name>/poses)",
       [&](ArgReader &r) { a.out_topic = r.value(); }},
      {"--retain-targets", "on|off",
       "also each target's last fused pose, retained, on "
       "poscom/<name>/targets/<id> (default: on)",
       [&](ArgReader &r) { a.retain_targets = r.choice("on", "off"); }},
      {"--qos", "0|1|2", "MQTT quality of service (default: 1)",
       [&](ArgReader &r) { a.mqtt.qos = r.integer(0, 2); }},
      {"--client-id", "ID",
       "persistent session under this id: the broker keeps QoS 1 lines "
       "while poscom-fuse restarts (default: none, a clean session)",
       [&](ArgReader &r) { a.mqtt.client_id = r.value(); }},
      {"--username", "U", "broker user (default: none)",
       [&](ArgReader &r) { a.mqtt.username = r.value(); }},
      {"--password", "P", "broker password (default: none)",
       [&](ArgReader &r) { a.mqtt.password = r.value(); }},
      {"--tls-ca", "FILE", "CA certificate: connect with TLS (default: no)",
       [&](ArgReader &r) { a.mqtt.tls_ca_file = r.value(); }},
      {"--count", "N", "stop after N fused lines (default: 0, never)",
       [&](ArgReader &r) { a.count = r.integer(0); }},
      {"--duration-s", "S", "stop after S seconds (default: 0, never)",
       [&](ArgReader &r) { a.duration_s = non_negative(r); }},
  };
}

std::vector<Option> fusion_options(Args &a) {
  FuserOptions &f = a.fuser;
  return {
      {"--input", "FILE",
       "a rig's recorded pose lines (once per rig); fuses files instead of "
       "the broker",
       [&](ArgReader &r) { a.inputs.push_back(r.value()); }},
      {"--out", "FILE",
       "also write the fused lines here ('-': stdout; default: stdout with "
       "--input, none live)",
       [&](ArgReader &r) { a.out = r.value(); }},
      {"--reference", "FRAME",
       "the cell frame the rigs publish in; lines in another are not fused "
       "(default: world)",
       [&](ArgReader &r) { f.reference = r.value(); }},
      {"--time-tolerance-ms", "T",
       "lines this close in capture time are one instant (default: 8, half "
       "a frame at 60 fps)",
       [&](ArgReader &r) { f.time_tolerance_ms = positive(r); }},
      {"--max-wait-ms", "T",
       "longest wait for a rig that has not reported (default: 50)",
       [&](ArgReader &r) { f.max_wait_ms = non_negative(r); }},
      {"--rig-timeout-ms", "T",
       "a rig unheard this long is not waited for (default: 1000)",
       [&](ArgReader &r) { f.rig_timeout_ms = positive(r); }},
      {"--max-clock-offset-ms", "T",
       "live: a line captured farther than this from its arrival is not "
       "fused (the rig's clock is off; default: 1000)",
       [&](ArgReader &r) { f.max_clock_offset_ms = positive(r); }},
      {"--rig-sigma-mm", "S",
       "placement uncertainty of each rig in the cell (mm, default: 0.2)",
       [&](ArgReader &r) { f.fusion.rig_sigma_mm = non_negative(r); }},
      {"--rig-sigma-deg", "S",
       "placement uncertainty of each rig (deg, default: 0.05)",
       [&](ArgReader &r) { f.fusion.rig_sigma_deg = non_negative(r); }},
      {"--max-disagreement-mm", "D",
       "a rig farther than this from the others disagrees (mm, default: 1)",
       [&](ArgReader &r) { f.fusion.max_disagreement_mm = positive(r); }},
      {"--max-disagreement-deg", "D",
       "the same for rotation (deg, default: 0.5)",
       [&](ArgReader &r) { f.fusion.max_disagreement_deg = positive(r); }},
      {"--flag-after", "N",
       "report a rig after N instants in a row of disagreement, and clear "
       "it after N of agreement (default: 3)",
       [&](ArgReader &r) { f.flag_after = r.integer(1, 1000); }},
  };
}

std::vector<Option> options(Args &a) {
  std::vector<Option> all = broker_options(a);
  for (Option &o : fusion_options(a))
    all.push_back(std::move(o));
  return all;
}

bool parse(int argc, char **argv, Args &a) {
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return false;
  if (!a.inputs.empty() && a.live_given)
    throw UsageError("--input fuses files; --host/--port the broker: not both");
  if (a.out_topic.empty())
    a.out_topic = "poscom/" + a.name + "/poses";
  if (!a.inputs.empty() && a.out.empty())
    a.out = "-";
  return true;
}

int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Where fused lines and rig reports go, and what was counted.
class Output {
public:
  explicit Output(const Args &a)
      : name_(a.name), count_(a.count), retain_targets_(a.retain_targets) {
    if (a.out == "-") {
      file_ = stdout;
    } else if (!a.out.empty()) {
      file_ = std::fopen(a.out.c_str(), "w");
      if (!file_)
        throw Error(a.out + ": cannot be written");
      owned_ = true;
    }
  }
  ~Output() {
    if (owned_)
      std::fclose(file_);
  }
  void set_link(MqttLink *link, const std::string &topic) {
    link_ = link;
    topic_ = topic;
  }
  void frames(const std::vector<FusedFrame> &fs) {
    for (const FusedFrame &f : fs) {
      if (count_ > 0 && written >= count_)
        return; // --count reached
      const std::string line = fused_json_line(f, name_);
      if (file_) {
        std::fputs(line.c_str(), file_);
        std::fputc('\n', file_);
        std::fflush(file_); // a line is whole or absent if we are killed
      }
      if (link_ && !link_->publish(topic_, line))
        ++unpublished;
      if (link_ && retain_targets_)
        for (const auto &[id, one] : fused_target_lines(f, name_))
          if (!link_->publish("poscom/" + name_ + "/targets/" +
                                  std::to_string(id),
                              one, true))
            ++unpublished;
      ++written;
    }
  }
  void rig_changes(const std::vector<RigChange> &changes) {
    for (const RigChange &c : changes) {
      const RigState &s = c.state;
      if (c.what == RigChange::What::kHeard)
        std::fprintf(stderr, "poscom-fuse: rig '%s' heard\n", s.rig.c_str());
      else if (s.flagged)
        std::fprintf(stderr,
                     "poscom-fuse: rig '%s' disagrees with the others: target "
                     "%d is %.2f mm, %.3f deg from their pose (moved, or "
                     "miscalibrated)\n",
                     s.rig.c_str(), s.target_id, s.offset_mm, s.offset_deg);
      else
        std::fprintf(stderr,
                     "poscom-fuse: rig '%s' agrees with the others "
                     "again\n",
                     s.rig.c_str());
      // Retained, and published when a rig is first heard too: a state left
      // on the broker by an earlier run is replaced at once.
      if (link_)
        link_->publish("poscom/" + name_ + "/rigs/" + s.rig, rig_state_json(s),
                       true);
    }
  }
  long written = 0, unpublished = 0;

private:
  std::string name_, topic_;
  long count_ = 0;
  bool retain_targets_ = true;
  std::FILE *file_ = nullptr;
  bool owned_ = false;
  MqttLink *link_ = nullptr;
};

/// Unparsable lines: counted, the first of each source shown.
struct BadLines {
  long count = 0;
  std::set<std::string> shown;
  void note(const std::string &source, const std::string &why) {
    ++count;
    if (shown.insert(source).second)
      std::fprintf(stderr, "poscom-fuse: skipped: %s\n", why.c_str());
  }
};

void print_summary(const PoseFuser &fuser, const Output &out,
                   const BadLines &bad, double cpu_s) {
  const FuserStats &s = fuser.stats();
  std::fprintf(stderr,
               "poscom-fuse: %lld lines from %zu rigs -> %lld instants fused "
               "(%lld after the full wait), %ld lines written",
               (long long)s.lines, fuser.rigs().size(), (long long)s.frames,
               (long long)s.timed_out, out.written);
  if (out.unpublished)
    std::fprintf(stderr, " (%ld not accepted by the broker)", out.unpublished);
  std::fprintf(stderr,
               "; not fused: %lld late, %lld duplicate, %lld without a rig "
               "name, %lld in another frame, %lld off the clock, %ld "
               "unparsable; %lld rig-target disagreements; CPU %.3f s (%.1f us "
               "per line)\n",
               (long long)s.late, (long long)s.duplicate, (long long)s.unnamed,
               (long long)s.other_reference, (long long)s.clock_offset,
               bad.count, (long long)s.disagreements, cpu_s,
               s.lines ? 1e6 * cpu_s / double(s.lines) : 0.0);
  for (const auto &[name, r] : fuser.rigs())
    std::fprintf(stderr, "  rig %s: %lld lines%s\n", name.c_str(),
                 (long long)r.lines, r.flagged ? ", DISAGREES" : "");
  if (s.unnamed)
    std::fprintf(stderr,
                 "poscom-fuse: name each rig (poscomlocate rig=, "
                 "poscom-locate --rig) so that its lines can be fused\n");
  if (s.other_reference)
    std::fprintf(stderr,
                 "poscom-fuse: lines not in the '%s' frame were not fused: "
                 "place each rig with the world map (or --reference)\n",
                 fuser.reference().c_str());
  if (s.clock_offset)
    std::fprintf(stderr,
                 "poscom-fuse: lines captured more than --max-clock-offset-ms "
                 "from their arrival were not fused: synchronise the rigs' "
                 "clocks (NTP) with this PC's\n");
}

struct TimedLine {
  PoseLine line;
  int64_t t_ns;
};

int fuse_files(const Args &a) {
  std::vector<TimedLine> all;
  BadLines bad;
  for (const std::string &path : a.inputs) {
    std::ifstream in(path);
    if (!in)
      throw Error(path + ": cannot be read");
    std::string text;
    int n = 0, good = 0;
    while (std::getline(in, text)) {
      const std::string where = path + ":" + std::to_string(++n);
      if (text.find_first_not_of(" \t\r") == std::string::npos)
        continue;
      PoseLine l;
      try {
        l = parse_pose_line(text, where);
      } catch (const Error &e) {
        bad.note(path, e.what());
        continue;
      }
      if (l.stamp.capture_utc_ns < 0)
        throw Error(where +
                    ": capture_utc is null: the rigs' files are "
                    "aligned by capture time (poscomjson and poscompublish "
                    "write it)");
      all.push_back({std::move(l), 0});
      all.back().t_ns = all.back().line.stamp.capture_utc_ns;
      ++good;
    }
    if (good == 0)
      throw Error(path + ": no pose line in it");
  }
  std::stable_sort(
      all.begin(), all.end(),
      [](const TimedLine &x, const TimedLine &y) { return x.t_ns < y.t_ns; });
  PoseFuser fuser(a.fuser);
  Output out(a);
  // Each line "arrives" at its capture time: waits are in capture time.
  for (const TimedLine &t : all) {
    out.frames(fuser.add(t.line, t.t_ns));
    out.rig_changes(fuser.take_rig_changes());
  }
  out.frames(fuser.flush());
  out.rig_changes(fuser.take_rig_changes());
  print_summary(fuser, out, bad, cpu_seconds());
  return 0;
}

std::atomic<bool> g_stop{false};

/// The fuser's clock live: UTC at the start, advanced by the steady clock,
/// so that a step of this PC's wall clock does not freeze or rush the
/// waits (a drift of the wall clock against it shows as clock offsets).
class FuserClock {
public:
  int64_t at(std::chrono::steady_clock::time_point t) const {
    return utc0_ns_ +
           std::chrono::duration_cast<std::chrono::nanoseconds>(t - steady0_)
               .count();
  }
  int64_t now() const { return at(std::chrono::steady_clock::now()); }

private:
  std::chrono::steady_clock::time_point steady0_ =
      std::chrono::steady_clock::now();
  int64_t utc0_ns_ = utc_now_ns();
};

int fuse_live(const Args &a) {
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  MqttLink link(a.mqtt, {a.topic});
  PoseFuser fuser(a.fuser);
  Output out(a);
  out.set_link(&link, a.out_topic);
  BadLines bad;
  const FuserClock clock;
  const auto start = std::chrono::steady_clock::now();
  while (!g_stop) {
    const std::string refused = link.refusal();
    if (!refused.empty())
      throw Error("MQTT: " + refused);
    // 5 ms: the resolution of the max-wait timer.
    for (const MqttMessage &m : link.take(std::chrono::milliseconds(5))) {
      if (m.topic == a.out_topic)
        continue; // our own output matches a wide pattern
      PoseLine l;
      try {
        l = parse_pose_line(m.payload, m.topic);
      } catch (const Error &e) {
        bad.note(m.topic, e.what());
        continue;
      }
      out.frames(fuser.add(l, clock.at(m.arrival)));
    }
    out.frames(fuser.poll(clock.now()));
    out.rig_changes(fuser.take_rig_changes());
    for (const std::string &e : link.take_events())
      std::fprintf(stderr, "poscom-fuse: %s\n", e.c_str());
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    if ((a.count > 0 && out.written >= a.count) ||
        (a.duration_s > 0 && elapsed >= a.duration_s))
      break;
  }
  out.frames(fuser.flush());
  out.rig_changes(fuser.take_rig_changes());
  // QoS 1 lines still in flight would be lost with the connection.
  if (!link.drain(std::chrono::seconds(2)))
    std::fprintf(stderr, "poscom-fuse: some fused lines were not "
                         "acknowledged by the broker within 2 s\n");
  print_summary(fuser, out, bad, cpu_seconds());
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-fuse", [&] {
    Args a;
    if (!parse(argc, argv, a))
      return 0;
    return a.inputs.empty() ? fuse_live(a) : fuse_files(a);
  });
}
