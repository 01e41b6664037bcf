// Soak: N stereo frames (default 100000) of a small rendered cell through
// appsrc x2 -> poscomdetect x2 -> poscomstereo -> poscomlocate ->
// poscomjson -> fakesink. Prints resident memory and live GstBuffers (the
// leaks tracer's count) after warm-up and at the end, and every element
// counter; exits 1 when RSS grew by more than --max-growth-kb, buffers are
// still alive once the pipeline is torn down, or a counter is not what the
// input implies.
//   soak [--frames N] [--warmup N] [--max-growth-kb K]
#include "gst_fixture.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <gst/app/gstappsrc.h>
#include <unistd.h>

using namespace poscom;
using namespace poscom::test;

namespace {

struct SoakOptions {
  long frames = 100000;
  long warmup = 2000; ///< frames before the first RSS reading
  long max_growth_kb = 4096;
};

long rss_kb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

/// The default cell seen by half-size cameras (640x512): small enough to be
/// fast, large enough that the targets are found (at 320x256 none is).
struct SmallCell {
  Scene scene;
  cv::Mat left, right, blank;
  std::string calibration;
};

SmallCell small_cell() {
  SmallCell c;
  c.scene = make_default_cell();
  for (auto &cam : c.scene.cameras) {
    cam.intrinsics.width /= 2;
    cam.intrinsics.height /= 2;
    cam.intrinsics.K.topRows<2>() *= 0.5;
  }
  c.left = render_view(c.scene, 0).image;
  c.right = render_view(c.scene, 1).image;
  c.blank = cv::Mat(c.left.size(), CV_8UC1, cv::Scalar(0));
  c.calibration = temp_dir("soak") + "/calib.yml";
  save_calibration(c.scene, c.calibration);
  return c;
}

guint64 u64(GstElement *e, const char *prop) {
  guint64 v = 0;
  g_object_get(e, prop, &v, nullptr);
  return v;
}

GstElement *by_name(GstElement *p, const char *name) {
  GstElement *e = gst_bin_get_by_name(GST_BIN(p), name);
  gst_object_unref(e); // the bin keeps it alive
  return e;
}

void print_counters(GstElement *p) {
  printf("  detect-left  frames %" G_GUINT64_FORMAT
         " targets %" G_GUINT64_FORMAT " rejections %" G_GUINT64_FORMAT "\n",
         u64(by_name(p, "dl"), "frames"), u64(by_name(p, "dl"), "targets"),
         u64(by_name(p, "dl"), "rejections"));
  printf("  detect-right frames %" G_GUINT64_FORMAT
         " targets %" G_GUINT64_FORMAT " rejections %" G_GUINT64_FORMAT "\n",
         u64(by_name(p, "dr"), "frames"), u64(by_name(p, "dr"), "targets"),
         u64(by_name(p, "dr"), "rejections"));
  GstElement *s = by_name(p, "s");
  printf("  stereo pairs %" G_GUINT64_FORMAT " dropped-left %" G_GUINT64_FORMAT
         " dropped-right %" G_GUINT64_FORMAT "\n",
         u64(s, "pairs"), u64(s, "dropped-left"), u64(s, "dropped-right"));
  GstElement *l = by_name(p, "loc");
  printf("  locate frames %" G_GUINT64_FORMAT " located %" G_GUINT64_FORMAT
         " rejected %" G_GUINT64_FORMAT "\n",
         u64(l, "frames"), u64(l, "located"), u64(l, "rejected"));
  GstElement *j = by_name(p, "js");
  printf("  json lines %" G_GUINT64_FORMAT " skipped %" G_GUINT64_FORMAT "\n",
         u64(j, "lines"), u64(j, "skipped"));
}

GstBuffer *wrap(const cv::Mat &img, long i) {
  return buffer_from_mat(img, GstClockTime(i) * 33 * GST_MSECOND,
                         33 * GST_MSECOND);
}

SoakOptions parse(int argc, char **argv) {
  SoakOptions o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const long v = std::atol(argv[i + 1]);
    if (a == "--frames")
      o.frames = v;
    else if (a == "--warmup")
      o.warmup = v;
    else if (a == "--max-growth-kb")
      o.max_growth_kb = v;
  }
  o.warmup = std::min(o.warmup, o.frames / 2);
  return o;
}

} // namespace

int main(int argc, char **argv) {
  request_buffer_tracer();
  gst_setup();
  const SoakOptions opt = parse(argc, argv);
  const SmallCell cell = small_cell();
  const std::string caps =
      gray_caps(cell.left.cols, cell.left.rows, "GRAY8", "30/1");
  const std::string desc =
      "appsrc name=l format=time block=true max-buffers=4 caps=" + caps +
      " ! poscomdetect name=dl ! s.sink_0 "
      "appsrc name=r format=time block=true max-buffers=4 caps=" +
      caps +
      " ! poscomdetect name=dr view=right ! s.sink_1 "
      "poscomstereo name=s mode=left ! poscomlocate name=loc "
      "post-messages=false reference=left-camera calibration=" +
      cell.calibration + " ! poscomjson name=js ! fakesink sync=false";
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  if (!p || err) {
    fprintf(stderr, "soak: pipeline: %s\n", err ? err->message : "?");
    return 1;
  }
  auto *src_l = GST_APP_SRC(by_name(p, "l"));
  auto *src_r = GST_APP_SRC(by_name(p, "r"));
  gst_element_set_state(p, GST_STATE_PLAYING);
  long start_kb = 0;
  double worst_push_ms = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < opt.frames; ++i) {
    if (i == opt.warmup) {
      start_kb = rss_kb();
      printf("after %ld warm-up frames: RSS %ld kB\n", i, start_kb);
      fflush(stdout);
    }
    const bool blank = i % 10 == 9; // a covered lens now and then
    const auto p0 = std::chrono::steady_clock::now();
    gst_app_src_push_buffer(src_l, wrap(blank ? cell.blank : cell.left, i));
    gst_app_src_push_buffer(src_r, wrap(blank ? cell.blank : cell.right, i));
    worst_push_ms =
        std::max(worst_push_ms, std::chrono::duration<double, std::milli>(
                                    std::chrono::steady_clock::now() - p0)
                                    .count());
  }
  gst_app_src_end_of_stream(src_l);
  gst_app_src_end_of_stream(src_r);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 120 * GST_SECOND,
      GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const bool eos = m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS;
  if (m && !eos) {
    GError *e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    fprintf(stderr, "soak: error: %s\n", e->message);
    g_error_free(e);
  }
  if (m)
    gst_message_unref(m);
  // Counted only while no buffer flows: the leaks tracer's listing refs
  // every live buffer, which races with streaming threads (in 1.22 a
  // buffer being freed meanwhile is reffed back to life, and other
  // elements see buffers they hold turn non-writable).
  const long eos_buffers = live_buffers();
  const long end_kb = rss_kb();
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  printf("after %ld frames: RSS %ld kB (%+ld kB since warm-up), %.1f s, "
         "%.0f pairs/s, worst push %.2f ms\n",
         opt.frames, end_kb, end_kb - start_kb, s, opt.frames / s,
         worst_push_ms);
  print_counters(p);
  GstElement *st = by_name(p, "s");
  GstElement *loc = by_name(p, "loc");
  const long blanks = opt.frames / 10;
  bool ok = eos;
  // Identical timestamps: every frame pairs, none is dropped.
  ok &= u64(st, "pairs") == guint64(opt.frames);
  ok &= u64(st, "dropped-left") + u64(st, "dropped-right") == 0;
  ok &= u64(loc, "frames") == guint64(opt.frames);
  ok &= u64(by_name(p, "js"), "lines") == guint64(opt.frames);
  // The rendered cell gives the same poses each frame: located is a
  // multiple of the frames with the cell in view.
  const guint64 seen = guint64(opt.frames - blanks);
  ok &= u64(loc, "located") > 0 && u64(loc, "located") % seen == 0;
  if (end_kb - start_kb > opt.max_growth_kb) {
    printf("soak: RSS grew %ld kB > %ld kB%s\n", end_kb - start_kb,
           opt.max_growth_kb,
           kRssMeansLeak ? "" : " (ASan build: not a leak measure, ignored)");
    ok = ok && !kRssMeansLeak;
  }
  gst_object_unref(bus);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);
  // Every buffer pushed was consumed: none may outlive the pipeline.
  const long end_buffers = live_buffers();
  printf("live GstBuffers: %ld at EOS, %ld after teardown (of %ld pushed)\n",
         eos_buffers, end_buffers, 2 * opt.frames);
  if (end_buffers != 0) {
    printf("soak: %s\n",
           end_buffers < 0 ? "leaks tracer not active" : "GstBuffers leaked");
    ok = false;
  }
  printf("soak: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
