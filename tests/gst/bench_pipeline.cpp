// Throughput of the element chain (a benchmark, not a test): 1280x1024
// stereo pairs through poscomdetect x2 -> poscomstereo -> poscomlocate ->
// poscomjson -> fakesink, fed from memory by appsrc (no decode). Prints
// pairs/s for both stereo modes and the detector's single-frame time.
#include "gst_fixture.h"

#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <vector>

using namespace poscom::test;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double pairs_per_second(int n_pairs, const char *mode, bool tracking) {
  const auto &pair = default_pair();
  const int w = pair.left.image.cols, h = pair.left.image.rows;
  const std::string caps = gray_caps(w, h, "GRAY8", "100/1");
  const std::string desc =
      "appsrc name=l format=time caps=" + caps +
      " ! poscomdetect tracking=" + (tracking ? "true" : "false") +
      " ! queue ! s.sink_0 appsrc name=r format=time caps=" + caps +
      " ! poscomdetect view=right tracking=" + (tracking ? "true" : "false") +
      " ! queue ! s.sink_1 poscomstereo "
      "name=s mode=" +
      mode + " ! poscomlocate calibration=" + default_calibration() +
      " ! poscomjson ! fakesink sync=false";
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  GstElement *src[2] = {gst_bin_get_by_name(GST_BIN(p), "l"),
                        gst_bin_get_by_name(GST_BIN(p), "r")};
  GstBuffer *base[2] = {buffer_from_mat(pair.left.image, 0),
                        buffer_from_mat(pair.right.image, 0)};
  // Queue every pair up front: shallow copies share the frame memory.
  for (int i = 0; i < n_pairs; ++i)
    for (int v = 0; v < 2; ++v) {
      GstBuffer *b = gst_buffer_copy(base[v]);
      GST_BUFFER_PTS(b) = i * 10 * GST_MSECOND;
      GST_BUFFER_DURATION(b) = 10 * GST_MSECOND;
      GstFlowReturn ret = GST_FLOW_OK;
      g_signal_emit_by_name(src[v], "push-buffer", b, &ret);
      gst_buffer_unref(b);
    }
  for (int v = 0; v < 2; ++v) {
    GstFlowReturn ret = GST_FLOW_OK;
    g_signal_emit_by_name(src[v], "end-of-stream", &ret);
  }
  const auto t0 = Clock::now();
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, GST_CLOCK_TIME_NONE,
      GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const double dt = seconds_since(t0);
  if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR)
    std::fprintf(stderr, "pipeline error: %s\n", bus_error(bus).c_str());
  gst_message_unref(m);
  guint64 pairs = 0;
  GstElement *s = gst_bin_get_by_name(GST_BIN(p), "s");
  g_object_get(s, "pairs", &pairs, nullptr);
  gst_object_unref(s);
  gst_element_set_state(p, GST_STATE_NULL);
  for (int v = 0; v < 2; ++v) {
    gst_buffer_unref(base[v]);
    gst_object_unref(src[v]);
  }
  gst_object_unref(bus);
  gst_object_unref(p);
  return double(pairs) / dt;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median single-frame time of the detector on the left view.
double detector_ms() {
  const poscom::Detector det(poscom::Catalog::thesis_default());
  const cv::Mat &img = default_pair().left.image;
  det.detect(img); // warm caches
  std::vector<double> ms;
  for (int i = 0; i < 50; ++i) {
    const auto t0 = Clock::now();
    det.detect(img);
    ms.push_back(1000.0 * seconds_since(t0));
  }
  return median(ms);
}

} // namespace

// bench_pipeline [PAIRS [RUNS]]: each mode RUNS times (interleaved, so load
// changes hit both alike), PAIRS pairs per run; prints every run and the
// median. The machine is shared: quote the median.
int main(int argc, char **argv) {
  gst_setup();
  const int n = argc > 1 ? std::max(10, std::atoi(argv[1])) : 400;
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const double ms = detector_ms();
  // Tracking (the default) and every frame in full, side by side; the
  // static default cell is tracking's best case (full scans every 10th
  // frame), poscom-bench --video the moving one.
  std::vector<double> left, sbs, left_full, sbs_full;
  for (int r = 0; r < runs; ++r) {
    left.push_back(pairs_per_second(n, "left", true));
    sbs.push_back(pairs_per_second(n, "side-by-side", true));
    left_full.push_back(pairs_per_second(n, "left", false));
    sbs_full.push_back(pairs_per_second(n, "side-by-side", false));
  }
  auto show = [](const char *name, const std::vector<double> &v) {
    std::printf("chain, %-28s median %.1f pairs/s  (runs:", name, median(v));
    for (double x : v)
      std::printf(" %.0f", x);
    std::printf(")\n");
  };
  std::printf("detector single frame (1280x1024, default cell): median "
              "%.2f ms\n",
              ms);
  std::printf("%d pairs per run, %d runs per mode\n", n, runs);
  show("mode=left tracking", left);
  show("mode=side-by-side tracking", sbs);
  show("mode=left full frames", left_full);
  show("mode=side-by-side full frames", sbs_full);
  std::printf("tracking / full frames (mode=left, medians): %.2fx\n",
              median(left) / median(left_full));
  std::printf("target >= 800 pairs/s (mode=left, tracking, median): %s\n",
              median(left) >= 800 ? "met" : "MISSED");
  return 0;
}
