// What publishing costs the chain (a benchmark, not a test): the chain of
// bench_pipeline (1280x1024 pairs from memory, mode=left) ending in
// `poscompublish ! fakesink` (a real mosquitto on localhost, QoS 1, one
// frame line and a retained line per target) against `poscomjson !
// fakesink`, runs interleaved in the same process. Prints pairs/s of both
// and what the publisher sent and dropped.
#include "appsrc_chain.h"
#include "mqtt_fixture.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <vector>

using namespace poscom::test;
using Clock = std::chrono::steady_clock;

namespace {

struct RunResult {
  double pairs_per_s = 0;
  guint64 published = 0, dropped = 0;
};

RunResult run_once(const std::string &tail, int n_pairs) {
  GstElement *p = gst_parse_launch(appsrc_chain(tail).c_str(), nullptr);
  push_pairs(p, n_pairs, 10 * GST_MSECOND);
  const auto t0 = Clock::now();
  const std::string err = run_to_eos(p);
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!err.empty())
    std::fprintf(stderr, "pipeline error: %s\n", err.c_str());
  RunResult r;
  guint64 pairs = 0;
  GstElement *s = gst_bin_get_by_name(GST_BIN(p), "s");
  g_object_get(s, "pairs", &pairs, nullptr);
  gst_object_unref(s);
  r.pairs_per_s = double(pairs) / dt;
  gst_element_set_state(p, GST_STATE_NULL); // flushes the publisher's queue
  if (GstElement *pub = gst_bin_get_by_name(GST_BIN(p), "pub")) {
    g_object_get(pub, "published", &r.published, "dropped", &r.dropped,
                 nullptr);
    gst_object_unref(pub);
  }
  gst_object_unref(p);
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void show(const char *name, const std::vector<double> &v) {
  std::printf("%-32s median %.1f pairs/s  (runs:", name, median(v));
  for (double x : v)
    std::printf(" %.0f", x);
  std::printf(")\n");
}

} // namespace

// bench_publish [PAIRS [RUNS]]
int main(int argc, char **argv) {
  gst_setup();
  const int n = argc > 1 ? std::max(10, std::atoi(argv[1])) : 400;
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  Broker broker(temp_dir("bench-publish"), free_port());
  const std::string publish = "! poscompublish name=pub host=127.0.0.1 port=" +
                              std::to_string(broker.port()) +
                              " rig=bench qos=1 ! fakesink sync=false";
  const std::string json = "! poscomjson ! fakesink sync=false";
  std::vector<double> with_publish, with_json;
  guint64 published = 0, dropped = 0;
  for (int r = 0; r < runs; ++r) {
    const RunResult a = run_once(publish, n);
    with_publish.push_back(a.pairs_per_s);
    published += a.published;
    dropped += a.dropped;
    with_json.push_back(run_once(json, n).pairs_per_s);
  }
  std::printf("%d pairs per run, %d runs each (interleaved)\n", n, runs);
  show("chain ! poscompublish ! fakesink", with_publish);
  show("chain ! poscomjson ! fakesink", with_json);
  std::printf("publisher: %lu messages acknowledged, %lu dropped (max-queue "
              "100)\n",
              (unsigned long)published, (unsigned long)dropped);
  return 0;
}
