// Live cameras: two appsrc is-live=true push rendered frames at their
// capture time (60 fps, pts = capture running time) through poscomdetect x2
// -> poscomstereo -> poscomlocate -> poscomjson -> a synchronised sink, with
// no latency set by hand. Faults: frames lost (GAP events, identity
// drop-probability), timestamp jitter, a camera stalling, a camera ending.
// The sink sits behind a queue so that its clock wait never holds back
// poscomlocate (nor, through it, poscomstereo).
// The counters account for every frame; a frame that came later than the
// latency budget (a scheduling stall on a loaded machine) counts as late.
#include "gst_fixture.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>
#include <gst/app/gstappsrc.h>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>
#include <sys/wait.h>
#include <thread>
#include <vector>

using namespace poscom;
using namespace poscom::test;

namespace {

constexpr int kFps = 60;
// The real-time tests below need two views detected at 60 fps. Under
// AddressSanitizer + UBSan the detector is too slow for that on 2 cores
// (250 of 360 frames late at 60 fps, 321 of 360 at 10 fps with a 1 s
// budget), so the figures would measure the sanitizer: those tests, and the
// recording killed after 3 s of wall clock, run in the release build; the
// format, ROI, live.sh and reference-timestamp tests run in both.
#ifdef POSCOM_TEST_ASAN
#define POSCOM_REAL_TIME_TEST()                                                \
  GTEST_SKIP() << "real-time test, run by the release build"
#else
#define POSCOM_REAL_TIME_TEST() (void)0
#endif
constexpr GstClockTime kPeriod = GST_SECOND / kFps;

/// The default cell seen by half-size cameras (640x512): the targets are
/// found, detection is fast enough for two views at 60 fps on a shared CPU.
struct SmallCell {
  Scene scene;
  cv::Mat view[2];
  std::string calibration;
};

/// The default cell rendered for both views, scaled by `scale` (the
/// cameras' sizes and focal lengths), with its calibration file.
SmallCell render_cell(double scale, const char *dir) {
  SmallCell s;
  s.scene = make_default_cell();
  for (auto &cam : s.scene.cameras) {
    cam.intrinsics.width = int(cam.intrinsics.width * scale);
    cam.intrinsics.height = int(cam.intrinsics.height * scale);
    cam.intrinsics.K.topRows<2>() *= scale;
  }
  s.view[0] = render_view(s.scene, 0).image;
  s.view[1] = render_view(s.scene, 1).image;
  s.calibration = temp_dir(dir) + "/calib.yml";
  save_calibration(s.scene, s.calibration);
  return s;
}

const SmallCell &small_cell() {
  static const SmallCell c = render_cell(0.5, "live");
  return c;
}

/// The default cell at the cameras' full 1280x1024 (the benchmark only).
const SmallCell &full_cell() {
  static const SmallCell c = render_cell(1.0, "live-full");
  return c;
}

/// What one camera does to frame i: deliver it (with a capture-time
/// offset), lose it (GAP event or silently), or end before it.
struct CameraScript {
  std::function<bool(int)> lost = [](int) { return false; };
  bool gap_events = false; ///< lost frames announced by a GAP event
  std::function<GstClockTimeDiff(int)> jitter = [](int) { return 0; };
  int end_before = -1; ///< EOS instead of frame end_before (-1: after all)
};

struct LiveRun {
  int frames = 0;
  GstClockTime period = kPeriod;
  std::string stereo_props, left_chain, right_chain;
  std::string detect_props;        ///< for both poscomdetect
  const SmallCell *cell = nullptr; ///< nullptr: small_cell()
  CameraScript camera[2];
};

struct LiveResult {
  guint64 pairs = 0, dropped[2] = {}, missing[2] = {}, missing_reason = 0,
          late_reason = 0, ended_reason = 0, single = 0;
  guint64 rendered = 0, late_at_sink = 0;
  std::set<GstClockTime> present[2]; ///< pts that reached each poscomdetect
  std::vector<GstClockTime> paired;  ///< left pts of each output pair
  std::vector<double> capture_to_pose_ms;
  std::vector<std::string> warnings;
  std::string error;
  double cpu_s = 0;
};

guint64 u64(GstElement *e, const char *name) {
  guint64 v = 0;
  g_object_get(e, name, &v, nullptr);
  return v;
}

GstPadProbeReturn record_present(GstPad *, GstPadProbeInfo *info,
                                 gpointer data) {
  auto *set =
      static_cast<std::pair<std::mutex, std::set<GstClockTime>> *>(data);
  std::lock_guard<std::mutex> lock(set->first);
  set->second.insert(GST_BUFFER_PTS(GST_PAD_PROBE_INFO_BUFFER(info)));
  return GST_PAD_PROBE_OK;
}

struct SinkProbe {
  GstElement *pipeline = nullptr;
  std::mutex m;
  std::vector<double> ms;
};

// Capture to pose: when poscomlocate hands the poses on, against the
// capture running time (the sink shows them later, at running time plus
// the pipeline latency).
GstPadProbeReturn record_latency(GstPad *pad, GstPadProbeInfo *info,
                                 gpointer data) {
  auto *p = static_cast<SinkProbe *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  GstClock *clock = gst_element_get_clock(p->pipeline);
  if (!clock)
    return GST_PAD_PROBE_OK;
  const GstClockTime now = gst_clock_get_time(clock);
  gst_object_unref(clock);
  const GstClockTime base = gst_element_get_base_time(p->pipeline);
  GstSegment *seg = nullptr;
  (void)pad;
  std::lock_guard<std::mutex> lock(p->m);
  (void)seg;
  p->ms.push_back(double(GST_CLOCK_DIFF(base + GST_BUFFER_PTS(b), now)) / 1e6);
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn record_pair(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *p =
      static_cast<std::pair<std::mutex, std::vector<GstClockTime>> *>(data);
  if (auto *m =
          gst_buffer_get_poscom_stereo_meta(GST_PAD_PROBE_INFO_BUFFER(info)))
    if (GST_CLOCK_TIME_IS_VALID(m->pts[0]) &&
        GST_CLOCK_TIME_IS_VALID(m->pts[1])) {
      std::lock_guard<std::mutex> lock(p->first);
      p->second.push_back(m->pts[0]);
    }
  return GST_PAD_PROBE_OK;
}

// One camera: waits for each frame's capture time on the pipeline clock,
// then pushes it with that pts.
void camera_thread(GstElement *pipeline, GstAppSrc *src, const cv::Mat &img,
                   const CameraScript &script, int frames,
                   GstClockTime period) {
  GstBuffer *proto = buffer_from_mat(img, 0, period);
  GstClock *clock = gst_pipeline_get_clock(GST_PIPELINE(pipeline));
  const GstClockTime base = gst_element_get_base_time(pipeline);
  for (int i = 0; i < frames; ++i) {
    if (i == script.end_before)
      break;
    const GstClockTime pts =
        GstClockTime(GstClockTimeDiff(i * period) + script.jitter(i)) +
        period; // the first frame at one period: jitter stays >= 0
    GstClockID id = gst_clock_new_single_shot_id(clock, base + pts);
    gst_clock_id_wait(id, nullptr);
    gst_clock_id_unref(id);
    if (script.lost(i)) {
      if (script.gap_events)
        gst_element_send_event(GST_ELEMENT(src),
                               gst_event_new_gap(pts, period));
      continue;
    }
    GstBuffer *b = gst_buffer_copy(proto);
    GST_BUFFER_PTS(b) = pts;
    if (gst_app_src_push_buffer(src, b) != GST_FLOW_OK)
      break;
  }
  gst_app_src_end_of_stream(src);
  gst_object_unref(clock);
  gst_buffer_unref(proto);
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

LiveResult run_live(const LiveRun &run) {
  gst_setup();
  const SmallCell &cell = run.cell ? *run.cell : small_cell();
  const std::string caps =
      gray_caps(cell.view[0].cols, cell.view[0].rows, "GRAY8", "60/1");
  auto src = [&](const char *name, const std::string &chain) {
    return std::string("appsrc name=") + name +
           " is-live=true format=time min-latency=0 max-bytes=0 caps=\"" +
           caps + "\" ! " + chain + " ";
  };
  const std::string calib = "calibration=" + cell.calibration;
  const std::string detect = calib + " " + run.detect_props;
  const std::string desc =
      src("l", run.left_chain + "poscomdetect name=dl view=left " + detect) +
      "! queue ! s.sink_0 " +
      src("r", run.right_chain + "poscomdetect name=dr view=right " + detect) +
      "! queue ! s.sink_1 poscomstereo name=s " + run.stereo_props +
      " ! queue ! poscomlocate name=loc " + calib +
      " ! poscomjson ! queue ! fakesink name=out sync=true qos=true "
      "max-lateness=20000000";
  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launch(desc.c_str(), &err);
  EXPECT_EQ(err, nullptr) << (err ? err->message : "") << "\n" << desc;
  LiveResult res;
  if (!pipeline)
    return res;
  GstElement *stereo = gst_bin_get_by_name(GST_BIN(pipeline), "s");
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipeline), "out");
  std::pair<std::mutex, std::set<GstClockTime>> present[2];
  std::pair<std::mutex, std::vector<GstClockTime>> paired;
  SinkProbe sink_probe;
  sink_probe.pipeline = pipeline;
  const char *detect_names[2] = {"dl", "dr"};
  for (int v = 0; v < 2; ++v) {
    GstElement *d = gst_bin_get_by_name(GST_BIN(pipeline), detect_names[v]);
    GstPad *pad = gst_element_get_static_pad(d, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, record_present,
                      &present[v], nullptr);
    gst_object_unref(pad);
    gst_object_unref(d);
  }
  GstPad *spad = gst_element_get_static_pad(stereo, "src");
  gst_pad_add_probe(spad, GST_PAD_PROBE_TYPE_BUFFER, record_pair, &paired,
                    nullptr);
  gst_object_unref(spad);
  GstElement *loc = gst_bin_get_by_name(GST_BIN(pipeline), "loc");
  GstPad *kpad = gst_element_get_static_pad(loc, "src");
  gst_object_unref(loc);
  gst_pad_add_probe(kpad, GST_PAD_PROBE_TYPE_BUFFER, record_latency,
                    &sink_probe, nullptr);
  gst_object_unref(kpad);

  GstBus *bus = gst_element_get_bus(pipeline);
  // Live: the pipeline plays before any frame (the sink prerolls on the
  // first one, which only the cameras below can send).
  EXPECT_NE(gst_element_set_state(pipeline, GST_STATE_PLAYING),
            GST_STATE_CHANGE_FAILURE);
  const double cpu0 = process_cpu_s();
  std::thread cams[2];
  const char *src_names[2] = {"l", "r"};
  GstElement *srcs[2];
  for (int v = 0; v < 2; ++v) {
    srcs[v] = gst_bin_get_by_name(GST_BIN(pipeline), src_names[v]);
    cams[v] = std::thread(camera_thread, pipeline, GST_APP_SRC(srcs[v]),
                          std::cref(cell.view[v]), std::cref(run.camera[v]),
                          run.frames, run.period);
  }
  const GstClockTime timeout =
      GstClockTime(run.frames) * run.period + 20 * GST_SECOND;
  bool done = false;
  const auto t_end =
      std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout);
  while (!done && std::chrono::steady_clock::now() < t_end) {
    GstMessage *m = gst_bus_timed_pop_filtered(
        bus, 100 * GST_MSECOND,
        GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR |
                       GST_MESSAGE_WARNING));
    if (!m)
      continue;
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS) {
      done = true;
    } else {
      GError *e = nullptr;
      if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        gst_message_parse_error(m, &e, nullptr);
        res.error = e->message;
        done = true;
      } else {
        gst_message_parse_warning(m, &e, nullptr);
        res.warnings.push_back(e->message);
      }
      g_error_free(e);
    }
    gst_message_unref(m);
  }
  EXPECT_TRUE(done) << "no EOS within the run time";
  res.cpu_s = process_cpu_s() - cpu0;
  res.pairs = u64(stereo, "pairs");
  res.dropped[0] = u64(stereo, "dropped-left");
  res.dropped[1] = u64(stereo, "dropped-right");
  res.missing[0] = u64(stereo, "missing-left");
  res.missing[1] = u64(stereo, "missing-right");
  res.missing_reason = u64(stereo, "dropped-partner-missing");
  res.late_reason = u64(stereo, "dropped-partner-late");
  res.ended_reason = u64(stereo, "dropped-partner-ended");
  res.single = u64(stereo, "single-frames");
  GstStructure *stats = nullptr;
  g_object_get(sink, "stats", &stats, nullptr);
  gst_structure_get_uint64(stats, "rendered", &res.rendered);
  gst_structure_get_uint64(stats, "dropped", &res.late_at_sink);
  gst_structure_free(stats);
  res.cpu_s = process_cpu_s() - cpu0;
  gst_element_set_state(pipeline, GST_STATE_NULL);
  for (int v = 0; v < 2; ++v) {
    cams[v].join();
    gst_object_unref(srcs[v]);
  }
  for (int v = 0; v < 2; ++v)
    res.present[v] = present[v].second;
  res.paired = paired.second;
  res.capture_to_pose_ms = sink_probe.ms;
  gst_object_unref(bus);
  gst_object_unref(sink);
  gst_object_unref(stereo);
  gst_object_unref(pipeline);
  return res;
}

/// Frames present in both views (same capture pts: no jitter).
size_t both_present(const LiveResult &r) {
  size_t n = 0;
  for (GstClockTime t : r.present[0])
    n += r.present[1].count(t);
  return n;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty())
    return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

void print_figures(const char *name, const LiveResult &r) {
  std::printf(
      "[ figures  ] %s: pairs %llu, dropped %llu/%llu (partner "
      "missing %llu, late %llu, ended %llu), missing %llu/%llu, "
      "rendered %llu, late at sink %llu, capture-to-pose p50 %.1f ms "
      "p99 %.1f ms, CPU %.2f ms per pair\n",
      name, (unsigned long long)r.pairs, (unsigned long long)r.dropped[0],
      (unsigned long long)r.dropped[1], (unsigned long long)r.missing_reason,
      (unsigned long long)r.late_reason, (unsigned long long)r.ended_reason,
      (unsigned long long)r.missing[0], (unsigned long long)r.missing[1],
      (unsigned long long)r.rendered, (unsigned long long)r.late_at_sink,
      percentile(r.capture_to_pose_ms, 0.5),
      percentile(r.capture_to_pose_ms, 0.99),
      r.pairs ? 1e3 * r.cpu_s / double(r.pairs) : 0.0);
}

/// On this shared 2-core machine a scheduling stall of up to ~0.1 s beyond
/// the latency budget happens now and then (a parallel build): a pair whose
/// frame came later than the budget is dropped as late. Those are counted
/// exactly; at most 5 % of the frames may be lost that way.
void expect_few_late(const LiveResult &r, int frames) {
  EXPECT_LE(int(r.late_reason), frames / 20);
}

/// Every output pair reached the sink in time, and nothing is unaccounted.
void expect_shown_and_balanced(const LiveResult &r) {
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.paired.size(), r.pairs);
  EXPECT_EQ(r.rendered + r.late_at_sink, r.pairs)
      << "pose lines the synchronised sink showed";
  EXPECT_LE(r.late_at_sink, r.pairs / 20);
  for (int v = 0; v < 2; ++v)
    EXPECT_EQ(r.pairs + r.dropped[v], r.present[v].size()) << "view " << v;
}

} // namespace

// No fault: every frame pairs, no latency set by hand.
TEST(Live, EveryPairPairs) {
  POSCOM_REAL_TIME_TEST();
  LiveRun run;
  run.frames = 180;
  const LiveResult r = run_live(run);
  print_figures("no faults", r);
  // A late frame is dropped as late, its partner as late or missing.
  EXPECT_LE(r.pairs, 180u);
  EXPECT_GE(r.pairs + r.late_reason, 180u);
  EXPECT_LE(r.missing_reason, r.late_reason);
  EXPECT_EQ(r.ended_reason, 0u);
  expect_few_late(r, run.frames);
  expect_shown_and_balanced(r);
}

// Lost frames announced by GAP events, on one view and on both.
TEST(Live, GapEventsAreMissingFrames) {
  POSCOM_REAL_TIME_TEST();
  for (bool both : {false, true}) {
    LiveRun run;
    run.frames = 120;
    run.camera[1].lost = [](int i) { return i % 5 == 2; };
    run.camera[1].gap_events = true;
    if (both) {
      run.camera[0].lost = [](int i) { return i % 7 == 3; };
      run.camera[0].gap_events = true;
    }
    const LiveResult r = run_live(run);
    print_figures(both ? "gap events, both views" : "gap events, right view",
                  r);
    EXPECT_LE(r.pairs, both_present(r));
    EXPECT_GE(r.pairs + r.late_reason, both_present(r));
    EXPECT_EQ(r.missing[1], 24u);
    EXPECT_EQ(r.missing[0], both ? 17u : 0u);
    expect_few_late(r, run.frames); // a gap is known at once: never late
    expect_shown_and_balanced(r);
  }
}

// identity drop-probability=0.2 (what a flaky USB link does), on one view
// and on both: no error, pairs = frames present in both views, exactly.
TEST(Live, RandomDropsOnOneAndBothViews) {
  POSCOM_REAL_TIME_TEST();
  for (bool both : {false, true}) {
    LiveRun run;
    run.frames = 180;
    run.right_chain = "identity drop-probability=0.2 ! ";
    if (both)
      run.left_chain = "identity drop-probability=0.2 ! ";
    const LiveResult r = run_live(run);
    print_figures(
        both ? "drop-probability 0.2, both" : "drop-probability 0.2, right", r);
    EXPECT_LT(r.present[1].size(), 170u);
    // A pair whose frame was late counts one or two drops; no other loss.
    EXPECT_LE(r.pairs, both_present(r));
    EXPECT_GE(r.pairs + r.late_reason, both_present(r));
    expect_few_late(r, run.frames);
    expect_shown_and_balanced(r);
  }
}

// +-5 ms capture jitter on the right view: within the default tolerance,
// every frame pairs.
TEST(Live, TimestampJitter) {
  POSCOM_REAL_TIME_TEST();
  LiveRun run;
  run.frames = 180;
  run.camera[1].jitter = [](int i) {
    static const std::vector<GstClockTimeDiff> j = [] {
      std::mt19937 rng(7);
      std::uniform_int_distribution<int> d(-5000, 5000);
      std::vector<GstClockTimeDiff> v;
      for (int k = 0; k < 1000; ++k)
        v.push_back(GstClockTimeDiff(d(rng)) * GST_USECOND);
      return v;
    }();
    return j[size_t(i) % j.size()];
  };
  const LiveResult r = run_live(run);
  print_figures("+-5 ms jitter", r);
  EXPECT_GE(r.pairs + r.late_reason, 180u);
  expect_few_late(r, run.frames);
  expect_shown_and_balanced(r);
}

// The right camera stalls 2 s (frames 60..179 never come, no GAP), then
// resumes: one warning, the left frames of the stall dropped as late,
// pairing resumes by itself.
TEST(Live, OneCameraStallsAndResumes) {
  POSCOM_REAL_TIME_TEST();
  LiveRun run;
  run.frames = 300;
  run.camera[1].lost = [](int i) { return i >= 60 && i < 180; };
  const LiveResult r = run_live(run);
  print_figures("right stalls 2 s", r);
  // Late, or missing when the right frame after the stall came first.
  EXPECT_GE(r.late_reason, 110u);
  EXPECT_GE(r.pairs + r.late_reason + r.missing_reason, 300u);
  EXPECT_GE(r.pairs, 176u);
  EXPECT_LE(r.pairs, 180u);
  ASSERT_FALSE(r.paired.empty());
  EXPECT_EQ(r.paired.back(), 300 * kPeriod);
  EXPECT_EQ(std::count_if(r.warnings.begin(), r.warnings.end(),
                          [](const std::string &w) {
                            return w.find("no frame for") != std::string::npos;
                          }),
            1);
  expect_shown_and_balanced(r);
}

// The right camera ends half-way: by default the stream stops; with
// on-view-end=continue the left view goes on alone with a warning.
TEST(Live, OneCameraEnds) {
  POSCOM_REAL_TIME_TEST();
  {
    LiveRun run;
    run.frames = 120;
    run.camera[1].end_before = 60;
    const LiveResult r = run_live(run);
    print_figures("right ends, stop", r);
    EXPECT_EQ(r.pairs, 60u);
    EXPECT_EQ(r.error, "");
    EXPECT_EQ(r.single, 0u);
  }
  {
    LiveRun run;
    run.frames = 120;
    run.stereo_props = "on-view-end=continue";
    run.camera[1].end_before = 60;
    const LiveResult r = run_live(run);
    print_figures("right ends, continue", r);
    EXPECT_LE(r.pairs, 60u);
    EXPECT_GE(r.pairs + r.late_reason, 60u);
    EXPECT_EQ(r.pairs + r.single + r.dropped[0], 120u);
    EXPECT_GE(r.single, 55u);
    EXPECT_EQ(r.error, "");
    EXPECT_EQ(std::count_if(r.warnings.begin(), r.warnings.end(),
                            [](const std::string &w) {
                              return w.find("ended") != std::string::npos;
                            }),
              1);
  }
}

namespace {

/// The GRAY8 frame as a camera would give it in `format`, neutral chroma:
/// full-range luma (the same values) or limited range (16 + v * 219 / 255,
/// rounded: 219 levels where GRAY8 has 255).
GstBuffer *yuv_frame(const cv::Mat &gray, GstVideoFormat format, bool limited,
                     GstVideoInfo *info) {
  gst_video_info_set_format(info, format, guint(gray.cols), guint(gray.rows));
  GST_VIDEO_INFO_COLORIMETRY(info).range =
      limited ? GST_VIDEO_COLOR_RANGE_16_235 : GST_VIDEO_COLOR_RANGE_0_255;
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, info->size, nullptr);
  GstVideoFrame f;
  gst_video_frame_map(&f, info, buf, GST_MAP_WRITE);
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&f); ++p)
    memset(GST_VIDEO_FRAME_PLANE_DATA(&f, p), 128,
           size_t(GST_VIDEO_FRAME_PLANE_STRIDE(&f, p)) *
               GST_VIDEO_FRAME_COMP_HEIGHT(&f, p == 0 ? 0 : 1));
  const int ps = GST_VIDEO_FRAME_COMP_PSTRIDE(&f, 0);
  auto *y0 = static_cast<guint8 *>(GST_VIDEO_FRAME_COMP_DATA(&f, 0));
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) {
      const int v = gray.at<uchar>(y, x);
      y0[y * GST_VIDEO_FRAME_COMP_STRIDE(&f, 0) + x * ps] =
          limited ? guint8(std::lround(16.0 + v * 219.0 / 255.0)) : guint8(v);
    }
  gst_video_frame_unmap(&f);
  GST_BUFFER_PTS(buf) = 0;
  return buf;
}
std::vector<GstPoscomTarget> detect_once(GstBuffer *buf, GstCaps *caps,
                                         const char *element = "poscomdetect") {
  GstHarness *h = gst_harness_new_parse(element);
  gst_harness_set_src_caps(h, caps);
  GstBuffer *out = gst_harness_push_and_pull(h, buf);
  std::vector<GstPoscomTarget> t;
  EXPECT_NE(out, nullptr);
  if (out) {
    if (auto *m = gst_buffer_get_poscom_detection_meta(out))
      t.assign(m->detections.targets,
               m->detections.targets + m->detections.n_targets);
    gst_buffer_unref(out);
  }
  gst_harness_teardown(h);
  return t;
}

} // namespace

struct Difference {
  double vertex_px = 0, ratio = 0;
};

Difference compare(const std::vector<GstPoscomTarget> &got,
                   const std::vector<GstPoscomTarget> &ref) {
  Difference d;
  EXPECT_EQ(got.size(), ref.size());
  for (size_t k = 0; k < std::min(got.size(), ref.size()); ++k) {
    EXPECT_EQ(got[k].id, ref[k].id);
    d.ratio = std::max(d.ratio, std::abs(got[k].ratio - ref[k].ratio));
    for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i)
      for (int c = 0; c < 2; ++c)
        d.vertex_px = std::max(d.vertex_px, std::abs(got[k].vertices_px[i][c] -
                                                     ref[k].vertices_px[i][c]));
  }
  return d;
}

// The same frames in a camera's YUV formats, read in place. Full-range
// luma: exactly the GRAY8 result (same reads). Limited range: the same ids;
// the vertices and ratios differ by the requantisation to 219 levels only.
// On the noise-free render a flat card face is one value, so its rounding
// does not average out: up to half a step (0.58 DN of 255) in each level,
// measured 0.0092 px and 0.0023 in ratio (bounded by 0.003 here). With a
// camera's 1 DN of read noise the levels' rounding averages out (ratio
// 0.0016), but the rounding is 0.33 DN more noise on every pixel, which
// moves the vertices as noise does (0.0104 px; bounded by 0.012). The same
// with response=fixed and with response=auto. Luma read as full range
// would shift the ratios by ~0.026 and lose ids.
TEST(Live, CameraFormatsEqualGray) {
  gst_setup();
  Scene noisy = small_cell().scene;
  noisy.conditions.read_noise_dn = 1.0;
  noisy.conditions.seed = 12;
  const cv::Mat noisy_view = render_view(noisy, 0).image;
  struct Frames {
    const char *name;
    const cv::Mat *gray;
    double max_vertex_px, max_ratio;
  };
  for (const Frames &fr :
       {Frames{"noise-free", &small_cell().view[0], 0.01, 0.003},
        Frames{"1 DN noise", &noisy_view, 0.012, 0.002}})
    for (const char *element :
         {"poscomdetect response=fixed", "poscomdetect response=auto"}) {
      const cv::Mat &gray = *fr.gray;
      const auto ref = detect_once(
          buffer_from_mat(gray, 0),
          gst_caps_from_string(gray_caps(gray.cols, gray.rows).c_str()),
          element);
      ASSERT_GE(ref.size(), 5u);
      for (GstVideoFormat fmt :
           {GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12, GST_VIDEO_FORMAT_YUY2,
            GST_VIDEO_FORMAT_UYVY}) {
        for (bool limited : {false, true}) {
          GstVideoInfo info;
          GstBuffer *buf = yuv_frame(gray, fmt, limited, &info);
          const auto got =
              detect_once(buf, gst_video_info_to_caps(&info), element);
          const Difference d = compare(got, ref);
          std::printf("[ figures  ] %s, %s, %s %s range vs GRAY8: %zu "
                      "targets, worst vertex difference %.4f px, worst ratio "
                      "difference %.4f\n",
                      fr.name, element, gst_video_format_to_string(fmt),
                      limited ? "limited" : "full", got.size(), d.vertex_px,
                      d.ratio);
          EXPECT_LE(d.vertex_px, limited ? fr.max_vertex_px : 0.0)
              << fr.name << " " << gst_video_format_to_string(fmt);
          EXPECT_LE(d.ratio, limited ? fr.max_ratio : 0.0)
              << fr.name << " " << gst_video_format_to_string(fmt);
        }
      }
    }
}

namespace {

struct Roi {
  int id;
  guint x, y, w, h;
  std::string view, label;
  double x_min;
};

std::vector<Roi> rois_of(GstBuffer *b) {
  std::vector<Roi> out;
  gpointer state = nullptr;
  while (GstMeta *m = gst_buffer_iterate_meta_filtered(
             b, &state, GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE)) {
    auto *r = reinterpret_cast<GstVideoRegionOfInterestMeta *>(m);
    Roi o{r->id, r->x, r->y, r->w, r->h, "", "", -1};
    if (GstStructure *d =
            gst_video_region_of_interest_meta_get_param(r, "detection")) {
      o.view = gst_structure_get_string(d, "view");
      o.label = gst_structure_get_string(d, "label");
      gst_structure_get_double(d, "x_min", &o.x_min);
    }
    out.push_back(o);
  }
  return out;
}

GstBuffer *detected(int view) {
  const cv::Mat &img = small_cell().view[view];
  GstHarness *h = gst_harness_new_parse(view ? "poscomdetect view=right"
                                             : "poscomdetect view=left");
  gst_harness_set_src_caps_str(h, gray_caps(img.cols, img.rows).c_str());
  GstBuffer *out = gst_harness_push_and_pull(h, buffer_from_mat(img, 0));
  gst_harness_teardown(h);
  return out;
}

} // namespace

// Side by side: both views' regions of interest reach readers downstream,
// the right ones shifted by the left width, tagged with their view, ROI id
// = target id, label poscom-<id>.
TEST(Live, RegionsOfInterestSideBySide) {
  gst_setup();
  GstBuffer *views[2] = {detected(0), detected(1)};
  const auto in_l = rois_of(views[0]), in_r = rois_of(views[1]);
  ASSERT_GE(in_l.size(), 5u);
  ASSERT_GE(in_r.size(), 5u);
  const int w = small_cell().view[0].cols, h = small_cell().view[0].rows;
  GstElement *e = gst_element_factory_make("poscomstereo", nullptr);
  GstHarness *l = gst_harness_new_with_element(e, "sink_0", "src");
  GstHarness *r = gst_harness_new_with_element(e, "sink_1", nullptr);
  gst_harness_set_src_caps_str(l, gray_caps(w, h).c_str());
  gst_harness_set_src_caps_str(r, gray_caps(w, h).c_str());
  gst_harness_push(l, views[0]);
  gst_harness_push(r, views[1]);
  GstBuffer *out = gst_harness_pull(l);
  ASSERT_NE(out, nullptr);
  const auto rois = rois_of(out);
  ASSERT_EQ(rois.size(), in_l.size() + in_r.size());
  for (size_t k = 0; k < rois.size(); ++k) {
    const bool right = k >= in_l.size();
    const Roi &src = right ? in_r[k - in_l.size()] : in_l[k];
    EXPECT_EQ(rois[k].view, right ? "right" : "left");
    EXPECT_EQ(rois[k].id, src.id);
    EXPECT_EQ(rois[k].label, "poscom-" + std::to_string(src.id));
    EXPECT_EQ(rois[k].x, src.x + (right ? guint(w) : 0u));
    EXPECT_EQ(rois[k].y, src.y);
    EXPECT_DOUBLE_EQ(rois[k].x_min, double(rois[k].x) / (2 * w));
  }
  gst_buffer_unref(out);
  gst_harness_teardown(r);
  gst_harness_teardown(l);
  gst_object_unref(e);
}

namespace {

std::string slurp(const std::string &path) {
  gchar *text = nullptr;
  gsize n = 0;
  if (!g_file_get_contents(path.c_str(), &text, &n, nullptr))
    return "";
  std::string s(text, n);
  g_free(text);
  return s;
}

/// Frames a demuxer and decoder get out of a (possibly cut) recording.
int decodable_frames(const std::string &path) {
  const std::string desc = "filesrc location=\"" + path +
                           "\" ! matroskademux ! vp8dec ! fakesink name=k";
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  if (!p)
    return -1;
  GstElement *k = gst_bin_get_by_name(GST_BIN(p), "k");
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 20 * GST_SECOND,
      GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  if (m)
    gst_message_unref(m);
  GstStructure *stats = nullptr;
  g_object_get(k, "stats", &stats, nullptr);
  guint64 rendered = 0;
  gst_structure_get_uint64(stats, "rendered", &rendered);
  gst_structure_free(stats);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(k);
  gst_object_unref(p);
  return int(rendered);
}

} // namespace

// kill -9 of a recording gst-launch (the live.sh sinks: poses through an
// unbuffered filesink, video as streamable Matroska): every pose line is
// whole, none computed well before the kill is lost, and the video decodes
// up to about a second before the kill.
TEST(Live, SigkillLeavesReadableFiles) {
  POSCOM_REAL_TIME_TEST(); // 3 s of wall clock; ASan start-up alone can
                           // take that
  gst_setup();
  const std::string dir = temp_dir("live-kill");
  const SmallCell &cell = small_cell();
  cv::imwrite(dir + "/l.png", cell.view[0]);
  cv::imwrite(dir + "/r.png", cell.view[1]);
  const std::string calib = "calibration=" + cell.calibration;
  auto view = [&](const char *file, const char *name) {
    return "multifilesrc location=" + dir + "/" + file +
           " loop=true caps=image/png,framerate=30/1 ! pngdec ! videoconvert ! "
           "video/x-raw,format=GRAY8 ! identity sync=true ! poscomdetect "
           "view=" +
           name + " " + calib + " ! queue ! ";
  };
  const std::string desc =
      view("l.png", "left") + "s.sink_0 " + view("r.png", "right") +
      "s.sink_1 poscomstereo name=s ! queue ! poscomlocate " + calib +
      " ! tee name=j j. ! queue ! poscomjson ! filesink location=" + dir +
      "/poses.jsonl buffer-mode=unbuffered sync=false j. ! queue ! "
      "videoconvert ! vp8enc deadline=1 keyframe-max-dist=30 ! "
      "matroskamux streamable=true ! filesink location=" +
      dir + "/rec.mkv sync=false";
  gchar **argv = nullptr;
  ASSERT_TRUE(g_shell_parse_argv(("gst-launch-1.0 -q " + desc).c_str(), nullptr,
                                 &argv, nullptr));
  GPid pid = 0;
  ASSERT_TRUE(g_spawn_async(nullptr, argv, nullptr, G_SPAWN_SEARCH_PATH,
                            nullptr, nullptr, &pid, nullptr));
  g_strfreev(argv);
  // Run about 3 s, then note how many lines are on disk 0.2 s before the kill.
  g_usleep(2800 * 1000);
  const std::string before = slurp(dir + "/poses.jsonl");
  g_usleep(200 * 1000);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  g_spawn_close_pid(pid);
  const std::string poses = slurp(dir + "/poses.jsonl");
  ASSERT_FALSE(poses.empty());
  EXPECT_EQ(poses.back(), '\n') << "a partial line";
  EXPECT_EQ(poses.compare(0, before.size(), before), 0);
  int lines = 0;
  size_t start = 0;
  for (size_t end; (end = poses.find('\n', start)) != std::string::npos;
       start = end + 1) {
    const std::string line = poses.substr(start, end - start);
    EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    ++lines;
  }
  const int frames = decodable_frames(dir + "/rec.mkv");
  std::printf("[ figures  ] kill -9 after 3 s: %d whole pose lines (%zu "
              "bytes 0.2 s before), %d video frames decodable\n",
              lines, before.size(), frames);
  EXPECT_GT(lines, 0);
  // 30 fps for ~3 s minus start-up; at most ~1 s lost.
  EXPECT_GE(frames, 30);
}

namespace {

/// Runs pipelines/live.sh with args (no display); exit status, output.
int live_sh(const std::vector<std::string> &args, std::string *out,
            std::string *err) {
  std::vector<gchar *> argv;
  const std::string script =
      std::string(std::getenv("POSCOM_SOURCE_DIR")) + "/pipelines/live.sh";
  argv.push_back(const_cast<gchar *>(script.c_str()));
  for (const auto &a : args)
    argv.push_back(const_cast<gchar *>(a.c_str()));
  argv.push_back(nullptr);
  gchar **env = g_get_environ();
  env =
      g_environ_setenv(env, "BUILD_DIR", std::getenv("POSCOM_BUILD_DIR"), TRUE);
  env = g_environ_unsetenv(env, "DISPLAY");
  env = g_environ_unsetenv(env, "WAYLAND_DISPLAY");
  gchar *o = nullptr, *e = nullptr;
  int status = -1;
  g_spawn_sync(nullptr, argv.data(), env, GSpawnFlags(0), nullptr, nullptr, &o,
               &e, &status, nullptr);
  g_strfreev(env);
  *out = o ? o : "";
  *err = e ? e : "";
  g_free(o);
  g_free(e);
  return g_spawn_check_wait_status(status, nullptr) ? 0 : 1;
}

} // namespace

// live.sh on a headless cell PC: no display sink unless asked, the MJPEG
// option decodes with jpegdec, a missing camera is one clear line.
TEST(Live, LiveScriptHeadlessAndErrors) {
  std::string out, err;
  ASSERT_EQ(
      live_sh({"--print", "/dev/video0", "/dev/video1", "c.yml"}, &out, &err),
      0)
      << err;
  EXPECT_EQ(out.find("autovideosink"), std::string::npos) << out;
  EXPECT_NE(out.find("fdsink fd=1"), std::string::npos) << out;
  ASSERT_EQ(live_sh({"--print", "--sink", "display", "--mjpeg", "/dev/video0",
                     "/dev/video1", "c.yml"},
                    &out, &err),
            0);
  EXPECT_NE(out.find("autovideosink"), std::string::npos);
  EXPECT_NE(out.find("image/jpeg,width=1280,height=1024 ! jpegdec"),
            std::string::npos)
      << out;
  EXPECT_NE(
      live_sh({"/dev/poscom-no-camera", "/dev/video1", "c.yml"}, &out, &err),
      0);
  EXPECT_EQ(err, "error: left camera /dev/poscom-no-camera: no such device "
                 "(ls /dev/video*)\n");
  EXPECT_EQ(out, "");
}

// Figures, not a test (run with --gtest_also_run_disabled_tests): capture
// to pose latency and CPU time per pair at 30 and 60 fps, 10 s each, at
// 640x512 and at 1280x1024 (there also with threads=2 per view).
TEST(Live, DISABLED_Benchmark) {
  struct Case {
    const char *name;
    const SmallCell *cell;
    const char *props;
  };
  for (const Case &c :
       {Case{"640x512", &small_cell(), ""}, Case{"1280x1024", &full_cell(), ""},
        Case{"1280x1024 threads=2", &full_cell(), "threads=2"}})
    for (int fps : {30, 60}) {
      LiveRun run;
      run.period = GST_SECOND / fps;
      run.frames = 10 * fps;
      run.cell = c.cell;
      run.detect_props = c.props;
      const LiveResult r = run_live(run);
      const std::string name = std::string("benchmark ") + c.name + " " +
                               std::to_string(fps) + " fps";
      print_figures(name.c_str(), r);
    }
}

// A source that stamps the capture time (GstReferenceTimestampMeta, e.g.
// the driver's) pairs by it, not by the pts: two frames 30 ms apart in pts
// but captured together pair; captured 30 ms apart they do not.
TEST(Live, PairsByReferenceTimestamp) {
  gst_setup();
  GstElement *e = gst_parse_launch("poscomstereo mode=left", nullptr);
  GstHarness *l = gst_harness_new_with_element(e, "sink_0", "src");
  GstHarness *r = gst_harness_new_with_element(e, "sink_1", nullptr);
  for (GstHarness *h : {l, r})
    gst_harness_set_src_caps_str(h, gray_caps(64, 48).c_str());
  GstCaps *ref = gst_caps_from_string("timestamp/x-unix");
  auto frame = [&](GstClockTime pts, GstClockTime capture) {
    GstBuffer *b = buffer_from_mat(cv::Mat(48, 64, CV_8UC1, cv::Scalar(9)), pts,
                                   10 * GST_MSECOND);
    gst_buffer_add_reference_timestamp_meta(b, ref, capture,
                                            GST_CLOCK_TIME_NONE);
    return b;
  };
  const GstClockTime t0 = 1000 * GST_SECOND;
  gst_harness_push(l, frame(0, t0));
  gst_harness_push(r, frame(30 * GST_MSECOND, t0)); // same capture
  gst_harness_push(l, frame(100 * GST_MSECOND, t0 + 100 * GST_MSECOND));
  gst_harness_push(r, frame(100 * GST_MSECOND, t0 + 130 * GST_MSECOND));
  for (GstHarness *h : {l, r})
    gst_harness_push_event(h, gst_event_new_eos());
  std::vector<GstClockTimeDiff> deltas;
  std::vector<GstClockTime> pts_right;
  GstBuffer *b = nullptr;
  while (gst_harness_pull_until_eos(l, &b) && b) {
    if (auto *m = gst_buffer_get_poscom_stereo_meta(b)) {
      deltas.push_back(m->running_time_delta);
      pts_right.push_back(m->pts[1]);
    }
    gst_buffer_unref(b);
  }
  ASSERT_EQ(deltas.size(), 1u);
  EXPECT_EQ(deltas[0], 0);
  EXPECT_EQ(pts_right[0], 30 * GST_MSECOND); // the first pair, by capture
  guint64 pairs = 0, dropped = 0;
  g_object_get(e, "pairs", &pairs, "dropped-partner-missing", &dropped,
               nullptr);
  EXPECT_EQ(pairs, 1u);
  EXPECT_EQ(dropped, 1u); // the left one: the right's capture is later
  gst_caps_unref(ref);
  gst_harness_teardown(r);
  gst_harness_teardown(l);
  gst_object_unref(e);
}
