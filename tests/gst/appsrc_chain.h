// The element chain of bench_pipeline, fed from memory: two appsrc (the
// rendered default cell) -> poscomdetect x2 -> poscomstereo ->
// poscomlocate -> TAIL. Shared by test_publish and bench_publish.
#pragma once

#include "gst_fixture.h"

#include <string>

namespace poscom::test {

/// The launch description; `tail` follows poscomlocate ("! ..." included).
inline std::string appsrc_chain(const std::string &tail,
                                const char *fps = "100/1") {
  const auto &pair = default_pair();
  const std::string caps =
      gray_caps(pair.left.image.cols, pair.left.image.rows, "GRAY8", fps);
  // The detectors take the calibration too, as the shipped pipelines'
  // do: without it they warn (once) that the lens bends the edges.
  const std::string cal = " calibration=" + default_calibration();
  return "appsrc name=l format=time caps=" + caps + " ! poscomdetect" + cal +
         " ! queue ! s.sink_0 appsrc name=r format=time caps=" + caps +
         " ! poscomdetect view=right" + cal +
         " ! queue ! s.sink_1 poscomstereo name=s mode=left ! poscomlocate" +
         cal + " " + tail;
}

/// Queues `n` pairs up front (shallow copies share the frame memory), PTS
/// i * period, then end-of-stream.
inline void push_pairs(GstElement *pipeline, int n, GstClockTime period) {
  const auto &pair = default_pair();
  GstElement *src[2] = {gst_bin_get_by_name(GST_BIN(pipeline), "l"),
                        gst_bin_get_by_name(GST_BIN(pipeline), "r")};
  GstBuffer *base[2] = {buffer_from_mat(pair.left.image, 0),
                        buffer_from_mat(pair.right.image, 0)};
  for (int i = 0; i < n; ++i)
    for (int v = 0; v < 2; ++v) {
      GstBuffer *b = gst_buffer_copy(base[v]);
      GST_BUFFER_PTS(b) = i * period;
      GST_BUFFER_DURATION(b) = period;
      GstFlowReturn ret = GST_FLOW_OK;
      g_signal_emit_by_name(src[v], "push-buffer", b, &ret);
      gst_buffer_unref(b);
    }
  for (int v = 0; v < 2; ++v) {
    GstFlowReturn ret = GST_FLOW_OK;
    g_signal_emit_by_name(src[v], "end-of-stream", &ret);
    gst_buffer_unref(base[v]);
    gst_object_unref(src[v]);
  }
}

/// Runs to end-of-stream or error; returns the error text ("" on EOS).
inline std::string run_to_eos(GstElement *pipeline,
                              GstClockTime timeout = 60 * GST_SECOND) {
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipeline);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, timeout, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  std::string err;
  if (!m) {
    err = "timeout";
  } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    GError *e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    err = e->message;
    g_error_free(e);
  }
  if (m)
    gst_message_unref(m);
  gst_object_unref(bus);
  return err;
}

} // namespace poscom::test
