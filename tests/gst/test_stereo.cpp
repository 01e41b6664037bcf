// poscomstereo: pairing by running time, drops, EOS on one pad, live
// timeout and latency, side-by-side and left output, copied detections.
#include "stereo_harness.h"

#include <vector>

using namespace poscom::test;

namespace {

constexpr int kW = 64, kH = 48;

// A frame whose pixels say which view and frame it is; with one detection.
GstBuffer *frame(int view, int id, GstClockTime pts) {
  GstBuffer *buf =
      buffer_from_mat(cv::Mat(kH, kW, CV_8UC1, cv::Scalar(view ? 200 : 50)),
                      pts, 33 * GST_MSECOND);
  const GstPoscomTarget t = synthetic_target(id, view);
  gst_buffer_add_poscom_detection_meta(buf, GstPoscomView(view), kW, kH, &t, 1,
                                       0);
  return buf;
}

std::vector<GstBuffer *> pull_all(GstHarness *h) {
  std::vector<GstBuffer *> out;
  GstBuffer *b = nullptr;
  while (gst_harness_pull_until_eos(h, &b) && b)
    out.push_back(b);
  return out;
}

void unref_all(std::vector<GstBuffer *> &v) {
  for (GstBuffer *b : v)
    gst_buffer_unref(b);
  v.clear();
}

} // namespace

TEST(Stereo, PairsEqualTimestampsAndCopiesDetections) {
  StereoHarness s("mode=left");
  for (int i = 0; i < 3; ++i) {
    gst_harness_push(s.left, frame(0, 4, i * 100 * GST_MSECOND));
    gst_harness_push(s.right, frame(1, 4, i * 100 * GST_MSECOND));
  }
  gst_harness_push_event(s.left, gst_event_new_eos());
  gst_harness_push_event(s.right, gst_event_new_eos());
  auto out = pull_all(s.left);
  ASSERT_EQ(out.size(), 3u);
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(GST_BUFFER_PTS(out[i]), i * 100 * GST_MSECOND);
    auto *m = gst_buffer_get_poscom_stereo_meta(out[i]);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->frame, i);
    EXPECT_FALSE(m->side_by_side);
    ASSERT_EQ(m->views[0].n_targets, 1u);
    ASSERT_EQ(m->views[1].n_targets, 1u);
    EXPECT_DOUBLE_EQ(m->views[1].targets[0].vertices_px[0][0],
                     synthetic_target(4, 1).vertices_px[0][0]);
    ASSERT_EQ(m->n_pairs, 1u);
    EXPECT_EQ(m->pairs[0].left, 0u);
    EXPECT_EQ(m->running_time_delta, 0);
  }
  EXPECT_EQ(s.stat("pairs"), 3u);
  EXPECT_EQ(s.stat("dropped-left") + s.stat("dropped-right"), 0u);
  unref_all(out);
}

TEST(Stereo, LeftModeForwardsTheLeftMemory) {
  StereoHarness s("mode=left");
  GstBuffer *l = frame(0, 4, 0);
  GstMemory *mem = gst_buffer_peek_memory(l, 0);
  gst_harness_push(s.left, l);
  gst_harness_push(s.right, frame(1, 4, 0));
  GstBuffer *out = gst_harness_pull(s.left);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(gst_buffer_peek_memory(out, 0), mem);
  gst_buffer_unref(out);
}

TEST(Stereo, MismatchedTimestampsWithinAndBeyondTolerance) {
  StereoHarness s("mode=left tolerance=5000000");
  // Right runs 3 ms late (paired), then a right frame 20 ms off (dropped
  // together with the left frame it cannot match).
  const GstClockTime lt[3] = {0, 100 * GST_MSECOND, 200 * GST_MSECOND};
  const GstClockTime rt[3] = {3 * GST_MSECOND, 120 * GST_MSECOND,
                              203 * GST_MSECOND};
  for (int i = 0; i < 3; ++i) {
    gst_harness_push(s.left, frame(0, 4, lt[i]));
    gst_harness_push(s.right, frame(1, 4, rt[i]));
  }
  gst_harness_push_event(s.left, gst_event_new_eos());
  gst_harness_push_event(s.right, gst_event_new_eos());
  auto out = pull_all(s.left);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(gst_buffer_get_poscom_stereo_meta(out[0])->running_time_delta,
            -3 * GST_MSECOND);
  EXPECT_EQ(GST_BUFFER_PTS(out[1]), 200 * GST_MSECOND);
  EXPECT_EQ(gst_buffer_get_poscom_stereo_meta(out[1])->pts[1],
            203 * GST_MSECOND);
  EXPECT_EQ(s.stat("dropped-left"), 1u);  // left 100 ms: older than 120 ms
  EXPECT_EQ(s.stat("dropped-right"), 1u); // right 120 ms: no partner
  unref_all(out);
}

TEST(Stereo, DroppedFramesOnOneSide) {
  StereoHarness s("mode=left");
  for (int i = 0; i < 6; ++i) {
    gst_harness_push(s.left, frame(0, 4, i * 100 * GST_MSECOND));
    if (i % 3 != 1) // the right camera loses frames 1 and 4
      gst_harness_push(s.right, frame(1, 4, i * 100 * GST_MSECOND));
  }
  gst_harness_push_event(s.left, gst_event_new_eos());
  gst_harness_push_event(s.right, gst_event_new_eos());
  auto out = pull_all(s.left);
  ASSERT_EQ(out.size(), 4u);
  const GstClockTime expect[4] = {0, 200, 300, 500};
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(GST_BUFFER_PTS(out[i]), expect[i] * GST_MSECOND);
  EXPECT_EQ(s.stat("dropped-left"), 2u);
  EXPECT_EQ(s.stat("dropped-right"), 0u);
  unref_all(out);
}

// The left camera ends; the right one keeps going and must not block.
TEST(Stereo, EosOnOnePadEndsTheStream) {
  StereoHarness s("mode=left");
  for (int i = 0; i < 2; ++i) {
    gst_harness_push(s.left, frame(0, 4, i * 100 * GST_MSECOND));
    gst_harness_push(s.right, frame(1, 4, i * 100 * GST_MSECOND));
  }
  gst_harness_push_event(s.left, gst_event_new_eos());
  for (int i = 2; i < 5; ++i) {
    const GstFlowReturn r =
        gst_harness_push(s.right, frame(1, 4, i * 100 * GST_MSECOND));
    EXPECT_TRUE(r == GST_FLOW_OK || r == GST_FLOW_EOS) << gst_flow_get_name(r);
  }
  auto out = pull_all(s.left); // returns at EOS without right's EOS
  EXPECT_EQ(out.size(), 2u);
  unref_all(out);
}

TEST(Stereo, SideBySideCapsAndPixels) {
  StereoHarness s("mode=side-by-side");
  gst_harness_push(s.left, frame(0, 4, 0));
  gst_harness_push(s.right, frame(1, 6, 0));
  GstBuffer *out = gst_harness_pull(s.left);
  ASSERT_NE(out, nullptr);
  GstCaps *caps = gst_pad_get_current_caps(s.left->sinkpad);
  GstVideoInfo info;
  ASSERT_TRUE(gst_video_info_from_caps(&info, caps));
  EXPECT_EQ(info.width, 2 * kW);
  EXPECT_EQ(info.height, kH);
  EXPECT_EQ(GST_VIDEO_INFO_MULTIVIEW_MODE(&info),
            GST_VIDEO_MULTIVIEW_MODE_SIDE_BY_SIDE);
  gst_caps_unref(caps);
  GstVideoFrame f;
  ASSERT_TRUE(gst_video_frame_map(&f, &info, out, GST_MAP_READ));
  const auto *row = static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) +
                    10 * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0);
  EXPECT_EQ(row[kW - 1], 50);
  EXPECT_EQ(row[kW], 200);
  gst_video_frame_unmap(&f);
  auto *m = gst_buffer_get_poscom_stereo_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_TRUE(m->side_by_side);
  EXPECT_EQ(m->n_pairs, 0u); // ids 4 and 6 do not pair
  gst_buffer_unref(out);
}

TEST(Stereo, SideBySideRefusesDifferentSizes) {
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomstereo", nullptr);
  GstHarness *l = gst_harness_new_with_element(e, "sink_0", "src");
  GstHarness *r = gst_harness_new_with_element(e, "sink_1", nullptr);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  gst_harness_set_src_caps_str(l, gray_caps(kW, kH).c_str());
  gst_harness_set_src_caps_str(r, gray_caps(kW * 2, kH).c_str());
  gst_harness_push(l, frame(0, 4, 0));
  gst_harness_push(r, buffer_from_mat(cv::Mat(kH, 2 * kW, CV_8UC1), 0));
  GstMessage *msg =
      gst_bus_timed_pop_filtered(bus, 5 * GST_SECOND, GST_MESSAGE_ERROR);
  ASSERT_NE(msg, nullptr);
  GError *err = nullptr;
  gst_message_parse_error(msg, &err, nullptr);
  EXPECT_NE(strstr(err->message, "side-by-side"), nullptr) << err->message;
  g_error_free(err);
  gst_message_unref(msg);
  gst_harness_teardown(r);
  gst_harness_teardown(l);
  gst_object_unref(bus);
  gst_object_unref(e);
}

// Live: upstream latency is reported as is; a buffer whose partner does not
// come within the latency is dropped on the aggregator timeout.
TEST(Stereo, LiveLatencyAndTimeout) {
  StereoHarness s("mode=left");
  for (GstHarness *h : {s.left, s.right}) {
    gst_harness_set_live(h, TRUE);
    gst_harness_set_upstream_latency(h, 40 * GST_MSECOND);
  }
  gst_harness_play(s.left);
  EXPECT_EQ(gst_harness_query_latency(s.left), 40 * GST_MSECOND);
  gst_harness_push(s.left, frame(0, 4, 0));
  // The right camera is silent: the clock wait for frame 0 times out.
  ASSERT_TRUE(gst_harness_crank_single_clock_wait(s.left));
  for (int i = 0; i < 100 && s.stat("dropped-left") == 0; ++i)
    g_usleep(10000);
  EXPECT_EQ(s.stat("dropped-left"), 1u);
  gst_harness_push(s.left, frame(0, 4, 100 * GST_MSECOND));
  gst_harness_push(s.right, frame(1, 4, 100 * GST_MSECOND));
  GstBuffer *out = gst_harness_pull(s.left);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(GST_BUFFER_PTS(out), 100 * GST_MSECOND);
  gst_buffer_unref(out);
  EXPECT_EQ(s.stat("pairs"), 1u);
}
