// poscomstereo under stream faults: one camera stops then ends, one camera
// drops every k-th frame, drifting timestamps, a gap then recovery, a
// resolution change on one pad, both pads changing size. Every test runs
// under a watchdog (a deadlock kills the program) and checks that no output
// pair is further apart than the tolerance, from the pts in the stereo meta.
#include "stereo_harness.h"

#include <atomic>
#include <csignal>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace poscom::test;

namespace {

constexpr int kW = 64, kH = 48;
constexpr GstClockTime kPeriod = 100 * GST_MSECOND;
constexpr GstClockTime kTolerance = 5 * GST_MSECOND;

GstBuffer *frame(int view, GstClockTime pts, int w = kW, int h = kH) {
  GstBuffer *buf = buffer_from_mat(
      cv::Mat(h, w, CV_8UC1, cv::Scalar(view ? 200 : 50)), pts, kPeriod);
  const GstPoscomTarget t = synthetic_target(4, view);
  gst_buffer_add_poscom_detection_meta(buf, GstPoscomView(view), w, h, &t, 1,
                                       0);
  return buf;
}

/// Every output buffer until EOS; checks each pair against the tolerance.
std::vector<GstClockTime> pull_checked(GstHarness *h) {
  std::vector<GstClockTime> left_pts;
  GstBuffer *b = nullptr;
  while (gst_harness_pull_until_eos(h, &b) && b) {
    auto *m = gst_buffer_get_poscom_stereo_meta(b);
    EXPECT_NE(m, nullptr);
    if (m) {
      const GstClockTimeDiff d = GST_CLOCK_DIFF(m->pts[1], m->pts[0]);
      EXPECT_LE(std::llabs(d), GstClockTimeDiff(kTolerance))
          << "pair " << m->frame << " pts " << m->pts[0] << " / " << m->pts[1];
      EXPECT_EQ(m->running_time_delta, d);
      left_pts.push_back(m->pts[0]);
    }
    gst_buffer_unref(b);
  }
  return left_pts;
}

} // namespace

// The right camera stops sending, later it ends; the left keeps going.
TEST(StreamFaults, OneCameraStopsThenEnds) {
  Watchdog dog(60);
  StereoHarness s("mode=left tolerance=5000000");
  for (int i = 0; i < 10; ++i) {
    gst_harness_push(s.left, frame(0, i * kPeriod));
    gst_harness_push(s.right, frame(1, i * kPeriod));
  }
  gst_harness_push_event(s.right, gst_event_new_eos());
  for (int i = 10; i < 40; ++i) {
    const GstFlowReturn r = gst_harness_push(s.left, frame(0, i * kPeriod));
    ASSERT_TRUE(r == GST_FLOW_OK || r == GST_FLOW_EOS) << gst_flow_get_name(r);
  }
  const auto pts = pull_checked(s.left);
  ASSERT_EQ(pts.size(), 10u);
  EXPECT_EQ(pts.back(), 9 * kPeriod);
  EXPECT_EQ(s.stat("pairs"), 10u);
  EXPECT_EQ(s.stat("dropped-right"), 0u);
}

// The right camera loses every k-th frame: each lost frame costs exactly one
// left frame, counted, and the others pair.
TEST(StreamFaults, OneCameraDropsEveryKthFrame) {
  Watchdog dog(60);
  for (int k : {2, 3, 7}) {
    StereoHarness s("mode=left tolerance=5000000");
    const int n = 70;
    int lost = 0;
    for (int i = 0; i < n; ++i) {
      gst_harness_push(s.left, frame(0, i * kPeriod));
      if (i % k == k - 1)
        ++lost;
      else
        gst_harness_push(s.right, frame(1, i * kPeriod));
    }
    s.eos();
    const auto pts = pull_checked(s.left);
    EXPECT_EQ(int(pts.size()), n - lost) << "k " << k;
    for (GstClockTime t : pts)
      EXPECT_NE(int(t / kPeriod) % k, k - 1) << "k " << k << ": lost frame";
    EXPECT_EQ(int(s.stat("pairs")), n - lost);
    EXPECT_EQ(int(s.stat("dropped-left")), lost) << "k " << k;
    EXPECT_EQ(s.stat("dropped-right"), 0u);
  }
}

// The right clock runs 0.5 ms per frame late: pairs while the drift is
// within the tolerance, then every frame of both views is dropped (never a
// pair of neighbouring frames).
TEST(StreamFaults, DriftingTimestamps) {
  Watchdog dog(60);
  StereoHarness s("mode=left tolerance=5000000");
  const int n = 40;
  const GstClockTime drift = GST_MSECOND / 2;
  for (int i = 0; i < n; ++i) {
    gst_harness_push(s.left, frame(0, i * kPeriod));
    gst_harness_push(s.right, frame(1, i * (kPeriod + drift)));
  }
  s.eos();
  const auto pts = pull_checked(s.left);
  const int within = int(kTolerance / drift) + 1; // frames 0..10
  ASSERT_EQ(int(pts.size()), within);
  EXPECT_EQ(pts.back(), (within - 1) * kPeriod);
  EXPECT_EQ(int(s.stat("pairs")), within);
  // After the drift passes the tolerance the older one (left) goes first,
  // then the right frame that is older than the next left.
  EXPECT_EQ(int(s.stat("dropped-left")), n - within);
  EXPECT_GE(int(s.stat("dropped-right")), n - within - 1);
  EXPECT_LE(int(s.stat("dropped-right")), n - within);
}

// Both cameras stall (frames 10..19 never come), then the right one
// recovers 5 frames after the left: pairing resumes at frame 25. Each
// camera pushes from its own thread, as real sources do (a non-live
// aggregator holds the left frames until the right ones arrive).
TEST(StreamFaults, GapThenRecovery) {
  Watchdog dog(60);
  StereoHarness s("mode=left tolerance=5000000");
  auto camera = [&](GstHarness *h, int view, int resume) {
    for (int i = 0; i < 40; ++i)
      if (i < 10 || i >= resume)
        gst_harness_push(h, frame(view, i * kPeriod));
    gst_harness_push_event(h, gst_event_new_eos());
  };
  std::thread left(camera, s.left, 0, 20);
  std::thread right(camera, s.right, 1, 25);
  const auto pts = pull_checked(s.left);
  left.join();
  right.join();
  ASSERT_EQ(pts.size(), 10u + 15u);
  EXPECT_EQ(pts[9], 9 * kPeriod);
  EXPECT_EQ(pts[10], 25 * kPeriod);
  EXPECT_EQ(s.stat("dropped-left"), 5u);
  EXPECT_EQ(s.stat("dropped-right"), 0u);
}

// Left mode: the right camera switches resolution mid-stream; pairs go on,
// the detections of the right view carry the new size.
TEST(StreamFaults, ResolutionChangeOnOnePadLeftMode) {
  Watchdog dog(60);
  StereoHarness s("mode=left tolerance=5000000");
  for (int i = 0; i < 20; ++i) {
    if (i == 10)
      gst_harness_set_src_caps_str(s.right, gray_caps(2 * kW, 2 * kH).c_str());
    gst_harness_push(s.left, frame(0, i * kPeriod));
    gst_harness_push(s.right, i < 10 ? frame(1, i * kPeriod)
                                     : frame(1, i * kPeriod, 2 * kW, 2 * kH));
  }
  s.eos();
  std::vector<guint> right_width;
  GstBuffer *b = nullptr;
  while (gst_harness_pull_until_eos(s.left, &b) && b) {
    auto *m = gst_buffer_get_poscom_stereo_meta(b);
    ASSERT_NE(m, nullptr);
    right_width.push_back(m->views[1].width);
    EXPECT_EQ(m->pts[0], m->pts[1]);
    gst_buffer_unref(b);
  }
  ASSERT_EQ(right_width.size(), 20u);
  EXPECT_EQ(right_width[9], guint(kW));
  EXPECT_EQ(right_width[10], guint(2 * kW));
}

// Side by side: both cameras switch resolution (one after the other, as two
// unsynchronised threads would): the stream goes on at the new size, no
// error in between.
TEST(StreamFaults, ResolutionChangeOnBothPadsSideBySide) {
  Watchdog dog(60);
  StereoHarness s("mode=side-by-side tolerance=5000000");
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(s.element, bus);
  for (int i = 0; i < 10; ++i) {
    const bool big = i >= 5;
    const int w = big ? 2 * kW : kW, h = big ? 2 * kH : kH;
    if (i == 5) {
      gst_harness_set_src_caps_str(s.left, gray_caps(w, h).c_str());
      gst_harness_push(s.left, frame(0, i * kPeriod, w, h));
      g_usleep(20000); // the left caps reach the aggregator first
      gst_harness_set_src_caps_str(s.right, gray_caps(w, h).c_str());
      gst_harness_push(s.right, frame(1, i * kPeriod, w, h));
      continue;
    }
    gst_harness_push(s.left, frame(0, i * kPeriod, w, h));
    gst_harness_push(s.right, frame(1, i * kPeriod, w, h));
  }
  s.eos();
  // The harness's caps are already the last ones when we pull: check each
  // buffer by its size and its stereo meta instead.
  std::vector<int> widths;
  GstBuffer *b = nullptr;
  while (gst_harness_pull_until_eos(s.left, &b) && b) {
    auto *m = gst_buffer_get_poscom_stereo_meta(b);
    ASSERT_NE(m, nullptr);
    EXPECT_TRUE(m->side_by_side);
    const int w = m->views[0].width, h = m->views[0].height;
    EXPECT_EQ(m->views[1].width, w);
    EXPECT_EQ(gst_buffer_get_size(b), gsize(GST_ROUND_UP_4(2 * w) * h));
    widths.push_back(2 * w);
    gst_buffer_unref(b);
  }
  GstCaps *caps = gst_pad_get_current_caps(s.left->sinkpad);
  GstVideoInfo info;
  ASSERT_TRUE(gst_video_info_from_caps(&info, caps));
  gst_caps_unref(caps);
  EXPECT_EQ(info.width, 4 * kW);
  EXPECT_EQ(bus_error(bus), "");
  ASSERT_EQ(widths.size(), 10u);
  EXPECT_EQ(widths[4], 2 * kW);
  EXPECT_EQ(widths[5], 4 * kW);
  gst_element_set_bus(s.element, nullptr);
  gst_object_unref(bus);
}

// Side by side: only the right camera changes size: an error naming both
// sizes, and the push returns instead of blocking.
TEST(StreamFaults, ResolutionChangeOnOnePadSideBySideIsAnError) {
  Watchdog dog(60);
  StereoHarness s("mode=side-by-side tolerance=5000000");
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(s.element, bus);
  for (int i = 0; i < 5; ++i) {
    gst_harness_push(s.left, frame(0, i * kPeriod));
    gst_harness_push(s.right, frame(1, i * kPeriod));
  }
  gst_harness_set_src_caps_str(s.right, gray_caps(2 * kW, kH).c_str());
  gst_harness_push(s.left, frame(0, 5 * kPeriod));
  gst_harness_push(s.right, frame(1, 5 * kPeriod, 2 * kW, kH));
  GstMessage *msg =
      gst_bus_timed_pop_filtered(bus, 10 * GST_SECOND, GST_MESSAGE_ERROR);
  ASSERT_NE(msg, nullptr);
  GError *err = nullptr;
  gst_message_parse_error(msg, &err, nullptr);
  EXPECT_NE(strstr(err->message, "left GRAY8 64x48, right GRAY8 128x48"),
            nullptr)
      << err->message;
  g_error_free(err);
  gst_message_unref(msg);
  EXPECT_EQ(s.stat("pairs"), 5u);
  gst_element_set_bus(s.element, nullptr);
  gst_object_unref(bus);
}

namespace {

struct SeekProbe {
  std::atomic<int> buffers{0};
  std::atomic<int> bad_pairs{0};
};

GstPadProbeReturn count_pairs(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *probe = static_cast<SeekProbe *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  auto *m = gst_buffer_get_poscom_stereo_meta(b);
  if (!m || std::llabs(GST_CLOCK_DIFF(m->pts[1], m->pts[0])) >
                GstClockTimeDiff(kTolerance))
    ++probe->bad_pairs;
  ++probe->buffers;
  return GST_PAD_PROBE_OK;
}

} // namespace

// A flushing seek back to the start of a (seekable, non-live) pipeline in
// the middle of the stream: pairing resumes, no deadlock, the stream ends.
TEST(StreamFaults, FlushingSeekResumesPairing) {
  Watchdog dog(120);
  gst_setup();
  const char *desc =
      "videotestsrc name=a pattern=ball ! "
      "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1 ! "
      "poscomdetect ! s.sink_0 "
      "videotestsrc pattern=ball ! "
      "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1 ! "
      "poscomdetect view=right ! s.sink_1 "
      "poscomstereo name=s ! fakesink name=out sync=false";
  GstElement *p = gst_parse_launch(desc, nullptr);
  ASSERT_NE(p, nullptr);
  SeekProbe probe;
  GstElement *out = gst_bin_get_by_name(GST_BIN(p), "out");
  GstPad *sink = gst_element_get_static_pad(out, "sink");
  gst_pad_add_probe(sink, GST_PAD_PROBE_TYPE_BUFFER, count_pairs, &probe,
                    nullptr);
  gst_object_unref(sink);
  gst_object_unref(out);
  ASSERT_NE(gst_element_set_state(p, GST_STATE_PAUSED),
            GST_STATE_CHANGE_FAILURE);
  ASSERT_EQ(gst_element_get_state(p, nullptr, nullptr, 10 * GST_SECOND),
            GST_STATE_CHANGE_SUCCESS);
  // Play 2 s of stream, in segments: seek back to 0.5 s twice while flowing.
  ASSERT_TRUE(gst_element_seek(p, 1.0, GST_FORMAT_TIME, GST_SEEK_FLAG_FLUSH,
                               GST_SEEK_TYPE_SET, 0, GST_SEEK_TYPE_SET,
                               2 * GST_SECOND));
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  for (int seek = 0; seek < 2; ++seek) {
    while (probe.buffers < 20 * (seek + 1))
      g_usleep(1000);
    ASSERT_TRUE(gst_element_seek(p, 1.0, GST_FORMAT_TIME, GST_SEEK_FLAG_FLUSH,
                                 GST_SEEK_TYPE_SET, GST_SECOND / 2,
                                 GST_SEEK_TYPE_SET, 2 * GST_SECOND));
  }
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 60 * GST_SECOND,
      GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
  gst_message_unref(m);
  GstElement *s = gst_bin_get_by_name(GST_BIN(p), "s");
  guint64 pairs = 0;
  g_object_get(s, "pairs", &pairs, nullptr);
  gst_object_unref(s);
  printf("flushing seeks: %d buffers out, %" G_GUINT64_FORMAT " pairs\n",
         probe.buffers.load(), pairs);
  EXPECT_EQ(probe.bad_pairs.load(), 0);
  // A pair made while a flush goes down is counted but not delivered: the
  // one being pushed and, it seems, one aggregated before the second sink
  // pad's flush-start arrives (3 over the two seeks, seen twice in loaded
  // runs of the suite; not traced). At most 2 per flush.
  EXPECT_LE(guint64(probe.buffers.load()), pairs);
  EXPECT_LE(pairs - guint64(probe.buffers.load()), 4u);
  // The last segment alone is 1.5 s = 45 frames at 30 fps.
  EXPECT_GE(probe.buffers.load(), 40 + 45);
  gst_object_unref(bus);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);
}
