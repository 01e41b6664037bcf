/**
 * SECTION:element-poscomstereo
 * @title: poscomstereo
 *
 * Pairs the left (sink_0) and right (sink_1) views of a stereo rig by
 * running time: two buffers whose running times differ by at most
 * #GstPoscomStereo:tolerance make a pair; a buffer that finds no partner is
 * dropped and counted. Live sources are handled through the aggregator
 * timeout: a buffer waits at most the pipeline latency for its partner, so
 * a stalled camera never blocks the other. The output carries a
 * #GstPoscomStereoMeta with both views' detections (copied from their
 * #GstPoscomDetectionMeta) and the targets paired by id.
 *
 * #GstPoscomStereo:mode picks the picture: `side-by-side` (one frame twice
 * as wide, caps multiview-mode=side-by-side) or `left` (the left buffer
 * itself, not copied).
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

#include <algorithm>
#include <cmath>
#include <cstring>
#include <gst/video/video.h>
#include <vector>

GST_DEBUG_CATEGORY_STATIC(gst_poscom_stereo_debug);
#define GST_CAT_DEFAULT gst_poscom_stereo_debug

enum {
  PROP_0,
  PROP_TOLERANCE,
  PROP_MODE,
  PROP_PAIRS,
  PROP_DROPPED_LEFT,
  PROP_DROPPED_RIGHT,
  PROP_LAST_DELTA,
};

/* Unsynchronised USB cameras at 30 fps are up to half a frame apart; 5 ms
 * keeps hardware-triggered pairs and rejects the neighbouring frame. */
#define DEFAULT_TOLERANCE (5 * GST_MSECOND)
#define DEFAULT_MODE GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE

#define STEREO_FORMATS                                                         \
  "{ GRAY8, GRAY16_LE, RGB, BGR, RGBx, BGRx, xRGB, xBGR, RGBA, BGRA, ARGB, "   \
  "ABGR, I420, NV12 }"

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

static GstClockTime running_time(GstAggregatorPad *pad, GstBuffer *buf) {
  const GstClockTime pts = GST_BUFFER_PTS(buf);
  if (!GST_CLOCK_TIME_IS_VALID(pts))
    return GST_CLOCK_TIME_NONE;
  GST_OBJECT_LOCK(pad);
  const GstClockTime rt =
      gst_segment_to_running_time(&pad->segment, GST_FORMAT_TIME, pts);
  GST_OBJECT_UNLOCK(pad);
  return rt;
}

// Live: a buffer waits for its partner until its running time + latency.
static GstClockTime gst_poscom_stereo_get_next_time(GstAggregator *agg) {
  auto *self = GST_POSCOM_STEREO(agg);
  GstClockTime next = GST_CLOCK_TIME_NONE;
  for (GstAggregatorPad *pad : {self->left_pad, self->right_pad}) {
    GstBuffer *buf = gst_aggregator_pad_peek_buffer(pad);
    if (!buf)
      continue;
    const GstClockTime rt = running_time(pad, buf);
    gst_buffer_unref(buf);
    if (GST_CLOCK_TIME_IS_VALID(rt) &&
        (!GST_CLOCK_TIME_IS_VALID(next) || rt < next))
      next = rt;
  }
  return next;
}

// The caps of the buffer at the head of a pad: the last CAPS event the
// aggregation thread handled on it (gst_pad_get_current_caps may already
// be the caps of a later buffer still queued).
static bool video_info_of(GstPoscomStereo *self, GstAggregatorPad *pad,
                          GstVideoInfo *info) {
  const int v = pad == self->left_pad ? 0 : 1;
  if (!self->view_info_valid[v])
    return false;
  *info = self->view_info[v];
  return true;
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
  GstVideoInfo left, right;
  if (!video_info_of(self, self->left_pad, &left) ||
      (mode == GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE &&
       !video_info_of(self, self->right_pad, &right))) {
    gst_pad_mark_reconfigure(agg->srcpad);
    return GST_AGGREGATOR_FLOW_NEED_DATA;
  }
  GstCaps *out;
  if (mode == GST_POSCOM_STEREO_MODE_LEFT) {
    out = gst_video_info_to_caps(&left);
  } else {
    if (GST_VIDEO_INFO_FORMAT(&left) != GST_VIDEO_INFO_FORMAT(&right) ||
        left.width != right.width || left.height != right.height) {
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
           GST_VIDEO_INFO_NAME(&left), left.width, left.height,
           GST_VIDEO_INFO_NAME(&right), right.width, right.height),
          ("use mode=left or convert/scale one view"));
      return GST_FLOW_NOT_NEGOTIATED;
    }
    GstVideoInfo sbs;
    gst_video_info_set_format(&sbs, GST_VIDEO_INFO_FORMAT(&left),
                              2 * left.width, left.height);
    sbs.fps_n = left.fps_n;
    sbs.fps_d = left.fps_d;
    sbs.par_n = left.par_n;
    sbs.par_d = left.par_d;
    GST_VIDEO_INFO_MULTIVIEW_MODE(&sbs) = GST_VIDEO_MULTIVIEW_MODE_SIDE_BY_SIDE;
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
  if (GstPoscomDetectionMeta *m = gst_buffer_get_poscom_detection_meta(buf)) {
    d = m->detections; // borrowed: copied by the stereo meta
    d.view = view;
  }
  return d;
}

// Both frames, plane by plane, into one twice as wide.
static GstBuffer *compose_side_by_side(GstPoscomStereo *self, GstBuffer *lb,
                                       GstBuffer *rb) {
  GstVideoInfo in, rin, out;
  if (!video_info_of(self, self->left_pad, &in) ||
      !video_info_of(self, self->right_pad, &rin) ||
      GST_VIDEO_INFO_FORMAT(&in) != GST_VIDEO_INFO_FORMAT(&rin) ||
      in.width != rin.width || in.height != rin.height)
    return nullptr;
  gst_video_info_set_format(&out, GST_VIDEO_INFO_FORMAT(&in), 2 * in.width,
                            in.height);
  GstBuffer *ob = gst_buffer_new_allocate(nullptr, out.size, nullptr);
  GstVideoFrame lf, rf, of;
  if (!gst_video_frame_map(&lf, &in, lb, GST_MAP_READ)) {
    gst_buffer_unref(ob);
    return nullptr;
  }
  if (!gst_video_frame_map(&rf, &rin, rb, GST_MAP_READ)) {
    gst_video_frame_unmap(&lf);
    gst_buffer_unref(ob);
    return nullptr;
  }
  gst_video_frame_map(&of, &out, ob, GST_MAP_WRITE);
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&of); ++p) {
    const int rows = GST_VIDEO_FRAME_COMP_HEIGHT(&lf, p);
    const int row_bytes = GST_VIDEO_FRAME_COMP_WIDTH(&lf, p) *
                          GST_VIDEO_FRAME_COMP_PSTRIDE(&lf, p);
    auto *dst = static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&of, p));
    const auto *ls = static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&lf, p));
    const auto *rs = static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&rf, p));
    for (int y = 0; y < rows; ++y) {
      guint8 *d = dst + y * GST_VIDEO_FRAME_PLANE_STRIDE(&of, p);
      memcpy(d, ls + y * GST_VIDEO_FRAME_PLANE_STRIDE(&lf, p), row_bytes);
      memcpy(d + row_bytes, rs + y * GST_VIDEO_FRAME_PLANE_STRIDE(&rf, p),
             row_bytes);
    }
  }
  gst_video_frame_unmap(&of);
  gst_video_frame_unmap(&rf);
  gst_video_frame_unmap(&lf);
  gst_buffer_copy_into(ob, lb, GST_BUFFER_COPY_TIMESTAMPS, 0, -1);
  return ob;
}

static GstFlowReturn push_pair(GstPoscomStereo *self, GstClockTimeDiff delta) {
  GstBuffer *lb = gst_aggregator_pad_pop_buffer(self->left_pad);
  GstBuffer *rb = gst_aggregator_pad_pop_buffer(self->right_pad);
  GST_OBJECT_LOCK(self);
  const GstPoscomStereoMode mode = self->mode;
  const guint64 frame = self->pairs++;
  self->last_delta = delta;
  GST_OBJECT_UNLOCK(self);
  const GstPoscomViewDetections l = view_of(lb, GST_POSCOM_VIEW_LEFT);
  const GstPoscomViewDetections r = view_of(rb, GST_POSCOM_VIEW_RIGHT);
  const auto pairs = pair_by_id(l, r);
  const bool sbs = mode == GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE;
  // lb stays referenced until the end: l borrows its detection meta. In
  // left mode the output is a shallow copy of it (same GstMemory).
  GstBuffer *out = sbs ? compose_side_by_side(self, lb, rb)
                       : gst_buffer_make_writable(gst_buffer_ref(lb));
  if (!out) {
    gst_buffer_unref(rb);
    gst_buffer_unref(lb);
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Could not map the views"),
                      (nullptr));
    return GST_FLOW_ERROR;
  }
  gst_buffer_add_poscom_stereo_meta(out, frame, &l, &r, GST_BUFFER_PTS(lb),
                                    GST_BUFFER_PTS(rb), delta, pairs.data(),
                                    guint(pairs.size()), sbs);
  gst_buffer_unref(rb);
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

static void drop(GstPoscomStereo *self, GstAggregatorPad *pad) {
  gst_aggregator_pad_drop_buffer(pad);
  GST_OBJECT_LOCK(self);
  if (pad == self->left_pad)
    self->dropped_left++;
  else
    self->dropped_right++;
  GST_OBJECT_UNLOCK(self);
  GST_DEBUG_OBJECT(pad, "dropped a buffer without partner");
}

static GstFlowReturn gst_poscom_stereo_aggregate(GstAggregator *agg,
                                                 gboolean timeout) {
  auto *self = GST_POSCOM_STEREO(agg);
  GstBuffer *lb = gst_aggregator_pad_peek_buffer(self->left_pad);
  GstBuffer *rb = gst_aggregator_pad_peek_buffer(self->right_pad);
  const bool l_eos = gst_aggregator_pad_is_eos(self->left_pad);
  const bool r_eos = gst_aggregator_pad_is_eos(self->right_pad);
  const GstClockTime lt = lb ? running_time(self->left_pad, lb) : 0;
  const GstClockTime rt = rb ? running_time(self->right_pad, rb) : 0;
  if (lb)
    gst_buffer_unref(lb);
  if (rb)
    gst_buffer_unref(rb);
  // One view ended: no pair can follow. What the other view still holds is
  // dropped and counted, so the counters account for every buffer.
  if ((!lb && l_eos) || (!rb && r_eos)) {
    GstAggregatorPad *rest = lb ? self->left_pad : self->right_pad;
    while (GstBuffer *b = gst_aggregator_pad_peek_buffer(rest)) {
      gst_buffer_unref(b);
      drop(self, rest);
    }
    return GST_FLOW_EOS;
  }
  if (!lb || !rb) {
    if (!timeout)
      return GST_AGGREGATOR_FLOW_NEED_DATA;
    drop(self, lb ? self->left_pad : self->right_pad); // partner too late
    return GST_FLOW_OK;
  }
  GST_OBJECT_LOCK(self);
  const guint64 tolerance = self->tolerance;
  GST_OBJECT_UNLOCK(self);
  // Untimestamped input pairs in arrival order.
  const bool timed = GST_CLOCK_TIME_IS_VALID(lt) && GST_CLOCK_TIME_IS_VALID(rt);
  const GstClockTimeDiff delta = timed ? GST_CLOCK_DIFF(rt, lt) : 0;
  if (guint64(std::llabs(delta)) <= tolerance)
    return push_pair(self, delta);
  drop(self, delta < 0 ? self->left_pad : self->right_pad); // the older one
  return GST_FLOW_OK;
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

static gboolean gst_poscom_stereo_start(GstAggregator *agg) {
  auto *self = GST_POSCOM_STEREO(agg);
  GST_OBJECT_LOCK(self);
  self->pairs = self->dropped_left = self->dropped_right = 0;
  self->last_delta = 0;
  GST_OBJECT_UNLOCK(self);
  self->view_info_valid[0] = self->view_info_valid[1] = FALSE;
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
  case PROP_DROPPED_LEFT:
    g_value_set_uint64(value, self->dropped_left);
    break;
  case PROP_DROPPED_RIGHT:
    g_value_set_uint64(value, self->dropped_right);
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
  self->pairs = self->dropped_left = self->dropped_right = 0;
  self->last_delta = 0;
  self->view_info_valid[0] = self->view_info_valid[1] = FALSE;
  self->left_pad = add_sink_pad(self, &sink_0_template);
  self->right_pad = add_sink_pad(self, &sink_1_template);
}

static void install_properties(GObjectClass *oc) {
  const auto ro = GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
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
  g_object_class_install_property(oc, PROP_PAIRS,
                                  g_param_spec_uint64("pairs", "Pairs",
                                                      "Stereo pairs output", 0,
                                                      G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_DROPPED_LEFT,
      g_param_spec_uint64("dropped-left", "Dropped left",
                          "Left buffers dropped without a "
                          "partner",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_DROPPED_RIGHT,
      g_param_spec_uint64("dropped-right", "Dropped right",
                          "Right buffers dropped without a "
                          "partner",
                          0, G_MAXUINT64, 0, ro));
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
}
