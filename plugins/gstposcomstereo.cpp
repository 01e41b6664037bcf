/**
 * SECTION:element-poscomstereo
 * @title: poscomstereo
 *
 * Pairs the left (sink_0) and right (sink_1) views of a stereo rig by
 * capture time: the running time of each buffer's pts, or the
 * #GstReferenceTimestampMeta of both buffers where the source sets one. Two
 * frames whose capture times differ by at most #GstPoscomStereo:tolerance
 * make a pair. The output carries a #GstPoscomStereoMeta with both views'
 * detections (copied from their #GstPoscomDetectionMeta) and the targets
 * paired by id.
 *
 * Live sources: a frame waits for its partner until its running time plus
 * the pipeline latency (the aggregator timeout), so a stalled camera never
 * blocks the other; poscomdetect reports its processing time as latency, so
 * no latency needs to be set by hand. A GAP event or gap buffer is a frame
 * the camera lost: counted (missing-left/-right), never paired, never an
 * error. A frame that finds no partner is dropped and counted by reason
 * (dropped-partner-missing, -late, -ended); a view silent for
 * #GstPoscomStereo:stall-warning posts one warning, and pairing resumes by
 * itself when it delivers again. When one view ends,
 * #GstPoscomStereo:on-view-end stops the stream or lets the other view go
 * on alone (a warning; its frames are output without pairs, the missing half
 * of a side-by-side frame black).
 *
 * #GstPoscomStereo:mode picks the picture: `side-by-side` (one frame twice
 * as wide, caps multiview-mode=side-by-side) or `left` (the left buffer
 * itself, not copied). Side by side carries both views'
 * #GstVideoRegionOfInterestMeta (the right view's shifted by the left
 * width), their "detection" parameters (label poscom-<id>, confidence,
 * normalised box) refitted to the wide frame and tagged with "view".
 *
 * Put a `queue` after poscomstereo when elements downstream synchronise to
 * the clock in its thread (a sink without a queue): its timeout must not
 * wait behind them.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc num-buffers=10 ! video/x-raw,format=GRAY8 !
 *   poscomdetect ! s.sink_0  videotestsrc num-buffers=10 !
 *   video/x-raw,format=GRAY8 ! poscomdetect view=right ! s.sink_1
 *   poscomstereo name=s ! fakesink
 * ]|
 */
#include "gstposcomstereo.h"

#include "gstposcomcommon.h"
#include "gstposcomsidebyside.h"
#include "gstposcomstereopairing.h"

#include <cmath>
#include <gst/video/video.h>
#include <vector>

GST_DEBUG_CATEGORY(gst_poscom_stereo_debug);
#define GST_CAT_DEFAULT gst_poscom_stereo_debug

enum {
  PROP_0,
  PROP_TOLERANCE,
  PROP_MODE,
  PROP_PAIRS,
  PROP_DROPPED_LEFT,
  PROP_DROPPED_RIGHT,
  PROP_LAST_DELTA,
  PROP_ON_VIEW_END,
  PROP_STALL_WARNING,
  PROP_MISSING_LEFT,
  PROP_MISSING_RIGHT,
  PROP_DROPPED_PARTNER_MISSING,
  PROP_DROPPED_PARTNER_LATE,
  PROP_DROPPED_PARTNER_ENDED,
  PROP_SINGLE_FRAMES,
};

/* Unsynchronised USB cameras at 30 fps are up to half a frame apart; 5 ms
 * keeps hardware-triggered pairs and rejects the neighbouring frame. */
#define DEFAULT_TOLERANCE (5 * GST_MSECOND)
#define DEFAULT_MODE GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE
#define DEFAULT_ON_VIEW_END GST_POSCOM_STEREO_VIEW_END_STOP
/* A camera at 30 fps silent for a second has stalled, not jittered. */
#define DEFAULT_STALL_WARNING (GST_SECOND)

#define STEREO_FORMATS                                                         \
  "{ GRAY8, GRAY16_LE, RGB, BGR, RGBx, BGRx, xRGB, xBGR, RGBA, BGRA, ARGB, "   \
  "ABGR, I420, NV12, YUY2, UYVY }"

static GstStaticPadTemplate sink_0_template = GST_STATIC_PAD_TEMPLATE(
    "sink_0", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(STEREO_FORMATS)));
static GstStaticPadTemplate sink_1_template = GST_STATIC_PAD_TEMPLATE(
    "sink_1", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(STEREO_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(STEREO_FORMATS)));

G_DEFINE_TYPE_WITH_CODE(GstPoscomStereo, gst_poscom_stereo, GST_TYPE_AGGREGATOR,
                        GST_DEBUG_CATEGORY_INIT(gst_poscom_stereo_debug,
                                                "poscomstereo", 0,
                                                "POSCOM stereo pairing"));
GST_ELEMENT_REGISTER_DEFINE(poscomstereo, "poscomstereo", GST_RANK_NONE,
                            GST_TYPE_POSCOM_STEREO);

GType gst_poscom_stereo_mode_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {
      {GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE,
       "Both views in one frame, twice as wide", "side-by-side"},
      {GST_POSCOM_STEREO_MODE_LEFT, "The left buffer, not copied", "left"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) {
    GType t = g_enum_register_static("GstPoscomStereoMode", values);
    g_once_init_leave(&type, t);
  }
  return type;
}

GType gst_poscom_stereo_view_end_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {
      {GST_POSCOM_STEREO_VIEW_END_STOP, "End the stream when either view ends",
       "stop"},
      {GST_POSCOM_STEREO_VIEW_END_CONTINUE,
       "Warn and output the other view alone until it ends too", "continue"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) {
    GType t = g_enum_register_static("GstPoscomStereoViewEnd", values);
    g_once_init_leave(&type, t);
  }
  return type;
}

using namespace poscom::gstelement;

// Live: a buffer waits for its partner until its running time + latency.
static GstClockTime gst_poscom_stereo_get_next_time(GstAggregator *agg) {
  return earliest_head_time(GST_POSCOM_STEREO(agg));
}

// The caps of the buffer at the head of view v: the last CAPS event the
// aggregation thread handled on its pad (gst_pad_get_current_caps may
// already be the caps of a later buffer still queued); nullptr while none.
static const GstVideoInfo *view_info(GstPoscomStereo *self, int v) {
  return self->view_info_valid[v] ? &self->view_info[v] : nullptr;
}

static bool both_views_queued(GstPoscomStereo *self) {
  bool both = true;
  for (GstAggregatorPad *pad : {self->left_pad, self->right_pad}) {
    GstBuffer *buf = gst_aggregator_pad_peek_buffer(pad);
    both = both && buf;
    if (buf)
      gst_buffer_unref(buf);
  }
  return both;
}

static GstFlowReturn gst_poscom_stereo_update_src_caps(GstAggregator *agg,
                                                       GstCaps *downstream,
                                                       GstCaps **ret) {
  auto *self = GST_POSCOM_STEREO(agg);
  GST_OBJECT_LOCK(self);
  const GstPoscomStereoMode mode = self->mode;
  GST_OBJECT_UNLOCK(self);
  const GstVideoInfo *left = view_info(self, 0), *right = view_info(self, 1);
  if (!left || (mode == GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE && !right)) {
    gst_pad_mark_reconfigure(agg->srcpad);
    return GST_AGGREGATOR_FLOW_NEED_DATA;
  }
  GstCaps *out;
  if (mode == GST_POSCOM_STEREO_MODE_LEFT) {
    out = gst_video_info_to_caps(left);
  } else {
    if (!same_format_and_size(*left, *right)) {
      // Both cameras switching size reach us one pad at a time: while a
      // view has no buffer in the new caps yet, wait for it.
      if (!both_views_queued(self)) {
        gst_pad_mark_reconfigure(agg->srcpad);
        return GST_AGGREGATOR_FLOW_NEED_DATA;
      }
      GST_ELEMENT_ERROR(
          self, CORE, NEGOTIATION,
          ("side-by-side needs both views in one format and size: left %s "
           "%dx%d, right %s %dx%d",
           GST_VIDEO_INFO_NAME(left), left->width, left->height,
           GST_VIDEO_INFO_NAME(right), right->width, right->height),
          ("use mode=left or convert/scale one view"));
      return GST_FLOW_NOT_NEGOTIATED;
    }
    const GstVideoInfo sbs = side_by_side_info(*left);
    out = gst_video_info_to_caps(&sbs);
  }
  *ret = gst_caps_intersect(out, downstream);
  gst_caps_unref(out);
  return GST_FLOW_OK;
}

// Targets paired by id; an id seen several times pairs the nearest rows
// (the views of a rig are roughly rectified), one to one.
static std::vector<GstPoscomPair> pair_by_id(const GstPoscomViewDetections &l,
                                             const GstPoscomViewDetections &r) {
  std::vector<GstPoscomPair> pairs;
  std::vector<bool> used(r.n_targets, false);
  for (guint i = 0; i < l.n_targets; ++i) {
    int best = -1;
    double best_dy = 0;
    for (guint j = 0; j < r.n_targets; ++j) {
      if (used[j] || r.targets[j].id != l.targets[i].id)
        continue;
      const double dy =
          std::abs(r.targets[j].center_px[1] - l.targets[i].center_px[1]);
      if (best < 0 || dy < best_dy)
        best = int(j), best_dy = dy;
    }
    if (best >= 0) {
      used[best] = true;
      pairs.push_back({i, guint(best)});
    }
  }
  return pairs;
}

static GstPoscomViewDetections view_of(GstBuffer *buf, GstPoscomView view) {
  GstPoscomViewDetections d{};
  d.view = view;
  if (!buf)
    return d;
  if (GstPoscomDetectionMeta *m = gst_buffer_get_poscom_detection_meta(buf)) {
    d = m->detections; // borrowed: copied by the stereo meta
    d.view = view;
  }
  return d;
}

// The output picture of a pair (either buffer may be nullptr: that view
// ended): side by side, or the left buffer itself (a shallow copy sharing
// its GstMemory; the right one while the left view has ended).
static GstBuffer *output_picture(GstPoscomStereo *self, GstBuffer *lb,
                                 GstBuffer *rb, bool sbs) {
  if (!sbs)
    return gst_buffer_make_writable(gst_buffer_ref(lb ? lb : rb));
  return side_by_side_picture(view_info(self, 0), view_info(self, 1), lb, rb);
}

// Pops the heads of the views that take part (a view that ended has none)
// and pushes their picture with the stereo meta.
static GstFlowReturn push_pair(GstPoscomStereo *self, bool use_l, bool use_r,
                               GstClockTimeDiff delta) {
  GstBuffer *lb =
      use_l ? gst_aggregator_pad_pop_buffer(self->left_pad) : nullptr;
  GstBuffer *rb =
      use_r ? gst_aggregator_pad_pop_buffer(self->right_pad) : nullptr;
  GST_OBJECT_LOCK(self);
  const GstPoscomStereoMode mode = self->mode;
  GST_OBJECT_UNLOCK(self);
  const guint64 frame = count_stereo_output(self, lb && rb, delta);
  const GstPoscomViewDetections l = view_of(lb, GST_POSCOM_VIEW_LEFT);
  const GstPoscomViewDetections r = view_of(rb, GST_POSCOM_VIEW_RIGHT);
  const auto pairs = pair_by_id(l, r);
  const bool sbs = mode == GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE;
  // lb and rb stay referenced until the end: l and r borrow their meta.
  GstBuffer *out = output_picture(self, lb, rb, sbs);
  if (!out) {
    if (rb)
      gst_buffer_unref(rb);
    if (lb)
      gst_buffer_unref(lb);
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Could not map the views"),
                      (nullptr));
    return GST_FLOW_ERROR;
  }
  gst_buffer_add_poscom_stereo_meta(
      out, frame, lb ? &l : nullptr, rb ? &r : nullptr,
      lb ? GST_BUFFER_PTS(lb) : GST_CLOCK_TIME_NONE,
      rb ? GST_BUFFER_PTS(rb) : GST_CLOCK_TIME_NONE, delta, pairs.data(),
      guint(pairs.size()), sbs);
  if (rb)
    gst_buffer_unref(rb);
  if (lb)
    gst_buffer_unref(lb);
  GST_LOG_OBJECT(self,
                 "pair %" G_GUINT64_FORMAT ": delta %" GST_STIME_FORMAT
                 ", %zu target pairs",
                 frame, GST_STIME_ARGS(delta), pairs.size());
  gst_aggregator_selected_samples(GST_AGGREGATOR(self), GST_BUFFER_PTS(out),
                                  GST_BUFFER_DTS(out), GST_BUFFER_DURATION(out),
                                  nullptr);
  return gst_aggregator_finish_buffer(GST_AGGREGATOR(self), out);
}
static GstFlowReturn gst_poscom_stereo_aggregate(GstAggregator *agg,
                                                 gboolean timeout) {
  auto *self = GST_POSCOM_STEREO(agg);
  const StereoChoice c = choose_stereo_pair(self, timeout);
  if (!c.output)
    return c.flow;
  return push_pair(self, c.use_left, c.use_right, c.delta);
}

static gboolean gst_poscom_stereo_sink_event(GstAggregator *agg,
                                             GstAggregatorPad *pad,
                                             GstEvent *event) {
  auto *self = GST_POSCOM_STEREO(agg);
  switch (GST_EVENT_TYPE(event)) {
  case GST_EVENT_CAPS: {
    GstCaps *caps;
    gst_event_parse_caps(event, &caps);
    const int v = pad == self->left_pad ? 0 : 1;
    self->view_info_valid[v] =
        gst_video_info_from_caps(&self->view_info[v], caps);
    gst_pad_mark_reconfigure(agg->srcpad);
    break;
  }
  case GST_EVENT_SEGMENT:
    // Output timestamps are the left view's: so is the output segment.
    if (pad == self->left_pad) {
      const GstSegment *segment;
      gst_event_parse_segment(event, &segment);
      gst_aggregator_update_segment(agg, segment);
    }
    break;
  default:
    break;
  }
  return GST_AGGREGATOR_CLASS(gst_poscom_stereo_parent_class)
      ->sink_event(agg, pad, event);
}
static void reset_counters_and_state(GstPoscomStereo *self) {
  reset_stereo_pairing(self);
  for (int v = 0; v < 2; ++v)
    self->view_info_valid[v] = FALSE;
}

static gboolean gst_poscom_stereo_start(GstAggregator *agg) {
  reset_counters_and_state(GST_POSCOM_STEREO(agg));
  return TRUE;
}

static void gst_poscom_stereo_set_property(GObject *object, guint prop_id,
                                           const GValue *value,
                                           GParamSpec *pspec) {
  auto *self = GST_POSCOM_STEREO(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_TOLERANCE:
    self->tolerance = g_value_get_uint64(value);
    break;
  case PROP_MODE:
    self->mode = static_cast<GstPoscomStereoMode>(g_value_get_enum(value));
    break;
  case PROP_ON_VIEW_END:
    self->on_view_end =
        static_cast<GstPoscomStereoViewEnd>(g_value_get_enum(value));
    break;
  case PROP_STALL_WARNING:
    self->stall_warning = g_value_get_uint64(value);
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_poscom_stereo_get_property(GObject *object, guint prop_id,
                                           GValue *value, GParamSpec *pspec) {
  auto *self = GST_POSCOM_STEREO(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_TOLERANCE:
    g_value_set_uint64(value, self->tolerance);
    break;
  case PROP_MODE:
    g_value_set_enum(value, self->mode);
    break;
  case PROP_PAIRS:
    g_value_set_uint64(value, self->pairs);
    break;
  case PROP_ON_VIEW_END:
    g_value_set_enum(value, self->on_view_end);
    break;
  case PROP_STALL_WARNING:
    g_value_set_uint64(value, self->stall_warning);
    break;
  case PROP_DROPPED_LEFT:
  case PROP_DROPPED_RIGHT:
    g_value_set_uint64(value, self->dropped[prop_id - PROP_DROPPED_LEFT]);
    break;
  case PROP_MISSING_LEFT:
  case PROP_MISSING_RIGHT:
    g_value_set_uint64(value, self->missing[prop_id - PROP_MISSING_LEFT]);
    break;
  case PROP_DROPPED_PARTNER_MISSING:
  case PROP_DROPPED_PARTNER_LATE:
  case PROP_DROPPED_PARTNER_ENDED:
    g_value_set_uint64(
        value, self->dropped_by_reason[prop_id - PROP_DROPPED_PARTNER_MISSING]);
    break;
  case PROP_SINGLE_FRAMES:
    g_value_set_uint64(value, self->single_frames);
    break;
  case PROP_LAST_DELTA:
    g_value_set_int64(value, self->last_delta);
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

static GstAggregatorPad *add_sink_pad(GstPoscomStereo *self,
                                      GstStaticPadTemplate *tmpl) {
  GstPadTemplate *templ = gst_static_pad_template_get(tmpl);
  auto *pad = GST_AGGREGATOR_PAD(
      g_object_new(GST_TYPE_AGGREGATOR_PAD, "name", tmpl->name_template,
                   "direction", GST_PAD_SINK, "template", templ, nullptr));
  gst_object_unref(templ);
  gst_element_add_pad(GST_ELEMENT(self), GST_PAD(pad));
  return pad;
}

static void gst_poscom_stereo_init(GstPoscomStereo *self) {
  self->tolerance = DEFAULT_TOLERANCE;
  self->mode = DEFAULT_MODE;
  self->on_view_end = DEFAULT_ON_VIEW_END;
  self->stall_warning = DEFAULT_STALL_WARNING;
  reset_counters_and_state(self);
  self->left_pad = add_sink_pad(self, &sink_0_template);
  self->right_pad = add_sink_pad(self, &sink_1_template);
}

static void install_live_properties(GObjectClass *oc) {
  g_object_class_install_property(
      oc, PROP_ON_VIEW_END,
      g_param_spec_enum("on-view-end", "On view end",
                        "When one view ends (EOS) before the other: stop, or "
                        "warn and output the other view alone",
                        GST_TYPE_POSCOM_STEREO_VIEW_END, DEFAULT_ON_VIEW_END,
                        GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                    GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      oc, PROP_STALL_WARNING,
      g_param_spec_uint64("stall-warning", "Stall warning",
                          "Warn once when a live view delivers no frame for "
                          "this long (ns; 0: never)",
                          0, G_MAXUINT64, DEFAULT_STALL_WARNING,
                          GParamFlags(G_PARAM_READWRITE |
                                      G_PARAM_STATIC_STRINGS |
                                      GST_PARAM_MUTABLE_PLAYING)));
  install_counter(oc, PROP_MISSING_LEFT, "missing-left",
                  "Left frames the camera lost (GAP events, gap buffers)");
  install_counter(oc, PROP_MISSING_RIGHT, "missing-right",
                  "Right frames the camera lost (GAP events, gap buffers)");
  install_counter(oc, PROP_DROPPED_PARTNER_MISSING, "dropped-partner-missing",
                  "Frames dropped because the other view lost their partner "
                  "(a gap, or its next frame came first)");
  install_counter(oc, PROP_DROPPED_PARTNER_LATE, "dropped-partner-late",
                  "Frames dropped because their partner did not arrive "
                  "within the latency (live)");
  install_counter(oc, PROP_DROPPED_PARTNER_ENDED, "dropped-partner-ended",
                  "Frames dropped because the other view ended");
  install_counter(oc, PROP_SINGLE_FRAMES, "single-frames",
                  "Frames output alone after the other view ended "
                  "(on-view-end=continue)");
}

static void install_properties(GObjectClass *oc) {
  const auto ro = GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
  install_live_properties(oc);
  g_object_class_install_property(
      oc, PROP_TOLERANCE,
      g_param_spec_uint64("tolerance", "Tolerance",
                          "Largest running-time difference of a pair "
                          "(ns)",
                          0, GST_SECOND, DEFAULT_TOLERANCE,
                          GParamFlags(G_PARAM_READWRITE |
                                      G_PARAM_STATIC_STRINGS |
                                      GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      oc, PROP_MODE,
      g_param_spec_enum("mode", "Mode",
                        "Output picture: both views side by side, or the left "
                        "buffer",
                        GST_TYPE_POSCOM_STEREO_MODE, DEFAULT_MODE,
                        GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                    GST_PARAM_MUTABLE_READY)));
  install_counter(oc, PROP_PAIRS, "pairs", "Stereo pairs output", "Pairs");
  install_counter(oc, PROP_DROPPED_LEFT, "dropped-left",
                  "Left buffers dropped without a partner", "Dropped left");
  install_counter(oc, PROP_DROPPED_RIGHT, "dropped-right",
                  "Right buffers dropped without a partner", "Dropped right");
  g_object_class_install_property(
      oc, PROP_LAST_DELTA,
      g_param_spec_int64("last-delta", "Last delta",
                         "Running time left minus right of the last "
                         "pair (ns)",
                         G_MININT64, G_MAXINT64, 0, ro));
}

static void gst_poscom_stereo_class_init(GstPoscomStereoClass *klass) {
  auto *oc = G_OBJECT_CLASS(klass);
  auto *ec = GST_ELEMENT_CLASS(klass);
  auto *ac = GST_AGGREGATOR_CLASS(klass);
  oc->set_property = gst_poscom_stereo_set_property;
  oc->get_property = gst_poscom_stereo_get_property;
  install_properties(oc);
  gst_element_class_add_static_pad_template_with_gtype(ec, &sink_0_template,
                                                       GST_TYPE_AGGREGATOR_PAD);
  gst_element_class_add_static_pad_template_with_gtype(ec, &sink_1_template,
                                                       GST_TYPE_AGGREGATOR_PAD);
  gst_element_class_add_static_pad_template_with_gtype(ec, &src_template,
                                                       GST_TYPE_AGGREGATOR_PAD);
  gst_element_class_set_static_metadata(
      ec, "POSCOM stereo pairing", "Combiner/Video",
      "Pairs left and right views by running time and attaches both views' "
      "target detections",
      "POSCOM developers");
  ac->aggregate = gst_poscom_stereo_aggregate;
  ac->get_next_time = gst_poscom_stereo_get_next_time;
  ac->update_src_caps = gst_poscom_stereo_update_src_caps;
  ac->sink_event = gst_poscom_stereo_sink_event;
  ac->start = gst_poscom_stereo_start;
  gst_type_mark_as_plugin_api(GST_TYPE_POSCOM_STEREO_MODE,
                              GstPluginAPIFlags(0));
  gst_type_mark_as_plugin_api(GST_TYPE_POSCOM_STEREO_VIEW_END,
                              GstPluginAPIFlags(0));
}
