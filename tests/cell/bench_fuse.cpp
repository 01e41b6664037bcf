// Load test of poscom-fuse (a benchmark: it reports figures): N rigs x 7
// targets x 60 fps of recorded pose lines through one mosquitto on a
// localhost port into poscom-fuse, the fused lines read back. The rigs'
// lines are recorded once from rendered rigs around the default cell and
// replayed with the capture time of each tick (rig k 0.3k ms late, as
// unsynchronised cameras are). Reports lines lost, fuse latency (the last
// rig line of an instant published -> its fused line received) and
// poscom-fuse's CPU per line.
//
//   bench_fuse [--rigs 10] [--seconds 10] [--fps 60]
#include "cell/fuse_process.h"
#include "cell/fusion_fixture.h"
#include "gst/mqtt_fixture.h"
#include "poscom/core/json_lines.h"
#include "poscom/core/pose_line_reader.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

using namespace poscom;

namespace {

int64_t utc_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty())
    return NAN;
  std::sort(v.begin(), v.end());
  return v[size_t(
      std::min<double>(double(v.size() - 1), q * double(v.size())))];
}

struct Args {
  int rigs = 10;
  double seconds = 10;
  double fps = 60;
};

Args parse(int argc, char **argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--rigs"))
      a.rigs = std::max(2, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--seconds"))
      a.seconds = std::max(0.5, std::atof(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--fps"))
      a.fps = std::max(1.0, std::atof(argv[i + 1]));
  }
  return a;
}

} // namespace

int main(int argc, char **argv) {
  const Args a = parse(argc, argv);
  const int frames = int(a.seconds * a.fps);
  // One recorded frame per rig, rigs spread over 40 deg around the cell.
  std::vector<FramePoses> rigs;
  for (int k = 0; k < a.rigs; ++k) {
    const double yaw = -20 + 40.0 * k / (a.rigs - 1);
    rigs.push_back(test::locate_rig(test::rig_scene(yaw, uint64_t(500 + k)),
                                    "rig-" + std::to_string(k)));
  }
  size_t poses = 0;
  for (const FramePoses &r : rigs)
    poses += r.targets.size();
  std::printf("bench_fuse: %d rigs x %d frames at %.0f fps, %zu poses per "
              "instant (recorded from rendered rigs)\n",
              a.rigs, frames, a.fps, poses);

  const std::string d = test::build_dir() + "/tests/cell/bench_fuse_tmp";
  std::filesystem::create_directories(d);
  const int port = test::free_port();
  test::Broker broker(d, port);
  test::Subscriber sub(port, "poscom/fused/poses");
  sub.wait_subscribed(std::chrono::seconds(5));
  test::FuseProcess fuse(
      {"--port", std::to_string(port), "--count", std::to_string(frames)},
      d + "/fuse.log");
  if (!fuse.wait_subscribed(std::chrono::seconds(10))) {
    std::fprintf(stderr, "poscom-fuse did not subscribe:\n%s\n",
                 test::read_all(d + "/fuse.log").c_str());
    return 1;
  }
  std::vector<int64_t> tick_ns(static_cast<size_t>(frames)),
      done_ns(static_cast<size_t>(frames));
  int refused = 0;
  {
    test::Publisher pub(port);
    const auto start = std::chrono::steady_clock::now();
    const int64_t start_utc_ns = utc_now_ns();
    const auto period = std::chrono::nanoseconds(int64_t(1e9 / a.fps));
    for (int f = 0; f < frames; ++f) {
      std::this_thread::sleep_until(start + period * f);
      // Cameras capture on time even when a line goes out late.
      tick_ns[size_t(f)] = start_utc_ns + period.count() * f;
      for (int k = 0; k < a.rigs; ++k) {
        LineStamp s;
        s.frame = f;
        s.capture_utc_ns = tick_ns[size_t(f)] + int64_t(k) * 300000;
        refused += !pub.publish("poscom/" + rigs[size_t(k)].rig + "/poses",
                                poses_json_line(s, rigs[size_t(k)]));
      }
      done_ns[size_t(f)] = utc_now_ns();
    }
    double cpu_s = 0;
    int rc = fuse.wait_exit(std::chrono::seconds(10), &cpu_s);
    const bool stopped = rc == -1;
    if (stopped) // fewer instants than --count: stop it for its summary
      rc = fuse.terminate(&cpu_s);
    sub.wait_count("", size_t(frames), std::chrono::seconds(5));
    const auto msgs = sub.messages();
    const auto arrivals = sub.arrivals_utc_ns();
    // Each fused line to its tick by capture time (mean of the rigs').
    // The first second apart: until every rig was heard for max-wait, the
    // fuser waits out each instant (rigs not yet heard).
    std::vector<double> latency_ms, steady_ms;
    std::vector<bool> seen(tick_ns.size(), false);
    long rig_lines = 0, complete = 0;
    for (size_t i = 0; i < msgs.size(); ++i) {
      const auto j = nlohmann::json::parse(msgs[i].second);
      const size_t n = j["rigs"].size();
      rig_lines += long(n);
      complete += n == size_t(a.rigs);
      const int64_t t =
          j["capture_utc"].is_string()
              ? parse_utc_iso8601_ns(j["capture_utc"].get<std::string>())
              : 0;
      const auto it =
          std::lower_bound(tick_ns.begin(), tick_ns.end(), t - int64_t(8e6));
      if (it == tick_ns.end())
        continue;
      const size_t f = size_t(it - tick_ns.begin());
      seen[f] = true;
      latency_ms.push_back(double(arrivals[i] - done_ns[f]) / 1e6);
      if (double(f) >= a.fps)
        steady_ms.push_back(latency_ms.back());
    }
    const long sent = long(frames) * a.rigs - refused;
    std::string missing;
    for (size_t f = 0; f < seen.size(); ++f)
      if (!seen[f])
        missing += " " + std::to_string(f);
    if (!missing.empty())
      std::printf("instants without a fused line:%s\n", missing.c_str());
    std::printf("published %ld lines (%d refused by the client); fused lines "
                "received %zu of %d, complete (all %d rigs) %ld; rig lines "
                "in them %ld: lost %ld\n",
                sent, refused, msgs.size(), frames, a.rigs, complete, rig_lines,
                sent - rig_lines);
    std::printf("fuse latency (last rig line published -> fused line "
                "received), after the first second: median %.2f ms, p99 "
                "%.2f ms, max %.2f ms; all instants: p99 %.2f ms, max %.2f "
                "ms\n",
                percentile(steady_ms, 0.5), percentile(steady_ms, 0.99),
                percentile(steady_ms, 1.0), percentile(latency_ms, 0.99),
                percentile(latency_ms, 1.0));
    std::printf("poscom-fuse: %sexit %d, CPU %.3f s = %.1f us per rig line, "
                "%.2f ms per instant, %.1f %% of one core at %.0f lines/s\n",
                stopped ? "short of --count, stopped: " : "", rc, cpu_s,
                1e6 * cpu_s / double(std::max(1L, rig_lines)),
                1e3 * cpu_s / std::max(1, frames), 100 * cpu_s / a.seconds,
                a.rigs * a.fps);
    std::printf("%s", test::read_all(d + "/fuse.log").c_str());
  }
  return 0;
}
