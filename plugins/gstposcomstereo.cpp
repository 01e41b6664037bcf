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

static int view_index(GstPoscomStereo *self, GstAggregatorPad *pad) {
  return pad == self->left_pad ? 0 : 1;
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

/// The frame at the head of one view: what pairing needs to know of it.
struct Head {
  bool present = false;
  bool gap = false; // GAP event or gap buffer: a frame the camera lost
  GstClockTime rt = GST_CLOCK_TIME_NONE;
  /// Capture time from a GstReferenceTimestampMeta (the source's clock,
  /// e.g. the V4L2 driver's), else none.
  GstClockTime reference = GST_CLOCK_TIME_NONE;
};

static Head peek_head(GstAggregatorPad *pad) {
  Head h;
  GstBuffer *buf = gst_aggregator_pad_peek_buffer(pad);
  if (!buf)
    return h;
  h.present = true;
  h.gap = GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_GAP) &&
          gst_buffer_get_size(buf) == 0;
  h.rt = running_time(pad, buf);
  if (GstReferenceTimestampMeta *m =
          gst_buffer_get_reference_timestamp_meta(buf, nullptr))
    h.reference = m->timestamp;
  gst_buffer_unref(buf);
  return h;
}

/// Left minus right capture time: the reference timestamps when both views
/// carry one, else the running times; 0 for untimestamped input (pairs in
/// arrival order).
static GstClockTimeDiff capture_delta(const Head &l, const Head &r) {
  if (GST_CLOCK_TIME_IS_VALID(l.reference) &&
      GST_CLOCK_TIME_IS_VALID(r.reference))
    return GST_CLOCK_DIFF(r.reference, l.reference);
  if (GST_CLOCK_TIME_IS_VALID(l.rt) && GST_CLOCK_TIME_IS_VALID(r.rt))
    return GST_CLOCK_DIFF(r.rt, l.rt);
  return 0;
}

// Live: a buffer waits for its partner until its running time + latency.
static GstClockTime gst_poscom_stereo_get_next_time(GstAggregator *agg) {
  auto *self = GST_POSCOM_STEREO(agg);
  GstClockTime next = GST_CLOCK_TIME_NONE;
  for (GstAggregatorPad *pad : {self->left_pad, self->right_pad}) {
    const Head h = peek_head(pad);
    if (h.present && GST_CLOCK_TIME_IS_VALID(h.rt) &&
        (!GST_CLOCK_TIME_IS_VALID(next) || h.rt < next))
      next = h.rt;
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
  if (!buf)
    return d;
  if (GstPoscomDetectionMeta *m = gst_buffer_get_poscom_detection_meta(buf)) {
    d = m->detections; // borrowed: copied by the stereo meta
    d.view = view;
  }
  return d;
}

// Black in one plane row of `bytes` bytes: luma 0 and neutral chroma
// (128) for YUV, 0 for gray and RGB.
static void fill_black_row(const GstVideoFormatInfo *f, guint plane,
                           guint8 *row, int bytes) {
  if (!GST_VIDEO_FORMAT_INFO_IS_YUV(f)) {
    memset(row, 0, size_t(bytes));
    return;
  }
  if (GST_VIDEO_FORMAT_INFO_N_PLANES(f) > 1) { // planar / semi-planar
    memset(row, plane == 0 ? 0 : 128, size_t(bytes));
    return;
  }
  // Packed 4:2:2 (YUY2, UYVY): luma bytes at the Y component's offset.
  const guint y_off = GST_VIDEO_FORMAT_INFO_POFFSET(f, 0);
  for (int i = 0; i < bytes; ++i)
    row[i] = guint8((guint(i) % 2) == y_off % 2 ? 0 : 128);
}

// Both frames, plane by plane, into one twice as wide. A missing view
// (nullptr: its camera ended, on-view-end=continue) is black.
static GstBuffer *compose_side_by_side(GstPoscomStereo *self, GstBuffer *lb,
                                       GstBuffer *rb) {
  GstVideoInfo lin, rin, out;
  const bool have_l = video_info_of(self, self->left_pad, &lin);
  const bool have_r = video_info_of(self, self->right_pad, &rin);
  if ((lb && !have_l) || (rb && !have_r) || (!lb && !rb))
    return nullptr;
  const GstVideoInfo &in = lb ? lin : rin;
  if (lb && rb &&
      (GST_VIDEO_INFO_FORMAT(&lin) != GST_VIDEO_INFO_FORMAT(&rin) ||
       lin.width != rin.width || lin.height != rin.height))
    return nullptr;
  gst_video_info_set_format(&out, GST_VIDEO_INFO_FORMAT(&in), 2 * in.width,
                            in.height);
  GstVideoFrame views[2], of;
  GstBuffer *bufs[2] = {lb, rb};
  for (int v = 0; v < 2; ++v) {
    if (bufs[v] &&
        !gst_video_frame_map(&views[v], &in, bufs[v], GST_MAP_READ)) {
      if (v == 1 && bufs[0])
        gst_video_frame_unmap(&views[0]);
      return nullptr;
    }
  }
  GstBuffer *ob = gst_buffer_new_allocate(nullptr, out.size, nullptr);
  gst_video_frame_map(&of, &out, ob, GST_MAP_WRITE);
  const GstVideoFrame &any = lb ? views[0] : views[1];
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&of); ++p) {
    const int rows = GST_VIDEO_FRAME_COMP_HEIGHT(&any, p);
    const int row_bytes = GST_VIDEO_FRAME_COMP_WIDTH(&any, p) *
                          GST_VIDEO_FRAME_COMP_PSTRIDE(&any, p);
    auto *dst = static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&of, p));
    for (int y = 0; y < rows; ++y) {
      guint8 *d = dst + y * GST_VIDEO_FRAME_PLANE_STRIDE(&of, p);
      for (int v = 0; v < 2; ++v) {
        guint8 *half = d + v * row_bytes;
        if (!bufs[v]) {
          fill_black_row(of.info.finfo, p, half, row_bytes);
          continue;
        }
        const auto *src =
            static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&views[v], p));
        memcpy(half, src + y * GST_VIDEO_FRAME_PLANE_STRIDE(&views[v], p),
               row_bytes);
      }
    }
  }
  gst_video_frame_unmap(&of);
  for (int v = 1; v >= 0; --v)
    if (bufs[v])
      gst_video_frame_unmap(&views[v]);
  gst_buffer_copy_into(ob, lb ? lb : rb, GST_BUFFER_COPY_TIMESTAMPS, 0, -1);
  return ob;
}

// The regions of interest of one view into the side-by-side frame: boxes
// shifted by the view's x offset, the normalised "detection" box refitted
// to the wider frame, each tagged with its view.
static void copy_rois(GstBuffer *out, GstBuffer *view_buf, guint x_offset,
                      const char *view, int out_width, int out_height) {
  gpointer state = nullptr;
  while (GstMeta *m = gst_buffer_iterate_meta_filtered(
             view_buf, &state, GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE)) {
    auto *in = reinterpret_cast<GstVideoRegionOfInterestMeta *>(m);
    GstVideoRegionOfInterestMeta *roi =
        gst_buffer_add_video_region_of_interest_meta_id(
            out, in->roi_type, in->x + x_offset, in->y, in->w, in->h);
    roi->id = in->id;
    roi->parent_id = in->parent_id;
    bool tagged = false;
    for (GList *l = in->params; l; l = l->next) {
      GstStructure *p =
          gst_structure_copy(static_cast<GstStructure *>(l->data));
      if (gst_structure_has_name(p, "detection")) {
        poscom::gstelement::set_detection_box(p, roi->x, roi->y, roi->w, roi->h,
                                              out_width, out_height);
        gst_structure_set(p, "view", G_TYPE_STRING, view, nullptr);
        tagged = true;
      }
      gst_video_region_of_interest_meta_add_param(roi, p);
    }
    if (!tagged)
      gst_video_region_of_interest_meta_add_param(
          roi, gst_structure_new("poscom-view", "view", G_TYPE_STRING, view,
                                 nullptr));
  }
}

// The output picture of a pair (either buffer may be nullptr: that view
// ended): side by side, or the left buffer itself (a shallow copy sharing
// its GstMemory; the right one while the left view has ended).
static GstBuffer *output_picture(GstPoscomStereo *self, GstBuffer *lb,
                                 GstBuffer *rb, bool sbs) {
  if (!sbs)
    return gst_buffer_make_writable(gst_buffer_ref(lb ? lb : rb));
  GstBuffer *out = compose_side_by_side(self, lb, rb);
  GstVideoInfo info;
  if (!out ||
      !video_info_of(self, lb ? self->left_pad : self->right_pad, &info))
    return out;
  if (lb)
    copy_rois(out, lb, 0, "left", 2 * info.width, info.height);
  if (rb)
    copy_rois(out, rb, guint(info.width), "right", 2 * info.width, info.height);
  return out;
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
  const guint64 frame = self->pairs + self->single_frames;
  if (lb && rb) {
    self->pairs++;
    self->last_delta = delta;
  } else {
    self->single_frames++;
  }
  GST_OBJECT_UNLOCK(self);
  if (lb && rb)
    for (int v = 0; v < 2; ++v)
      if (self->stalled[v]) {
        self->stalled[v] = FALSE;
        GST_ELEMENT_INFO(self, STREAM, FAILED,
                         ("The %s view delivers frames again: pairing resumed",
                          v == 0 ? "left" : "right"),
                         (nullptr));
      }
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

static const char *drop_reason_name(GstPoscomStereoDropReason r) {
  switch (r) {
  case GST_POSCOM_STEREO_DROP_PARTNER_MISSING:
    return "partner missing";
  case GST_POSCOM_STEREO_DROP_PARTNER_LATE:
    return "partner not within the latency";
  default:
    return "partner view ended";
  }
}

// A frame that arrived and has no partner: dropped and counted.
static void drop(GstPoscomStereo *self, GstAggregatorPad *pad,
                 GstPoscomStereoDropReason reason) {
  if (GstBuffer *b = gst_aggregator_pad_peek_buffer(pad)) {
    GST_DEBUG_OBJECT(pad, "dropping the frame of pts %" GST_TIME_FORMAT,
                     GST_TIME_ARGS(GST_BUFFER_PTS(b)));
    gst_buffer_unref(b);
  }
  gst_aggregator_pad_drop_buffer(pad);
  GST_OBJECT_LOCK(self);
  self->dropped[view_index(self, pad)]++;
  self->dropped_by_reason[reason]++;
  GST_OBJECT_UNLOCK(self);
  GST_DEBUG_OBJECT(pad, "dropped a frame: %s", drop_reason_name(reason));
}

// A frame the camera lost (gap): counted, never paired, never an error.
static void take_gap(GstPoscomStereo *self, GstAggregatorPad *pad,
                     const Head &h) {
  const int v = view_index(self, pad);
  gst_aggregator_pad_drop_buffer(pad);
  self->last_gap_rt[v] = h.rt;
  GST_OBJECT_LOCK(self);
  self->missing[v]++;
  GST_OBJECT_UNLOCK(self);
  GST_DEBUG_OBJECT(pad, "gap at %" GST_TIME_FORMAT, GST_TIME_ARGS(h.rt));
}

static guint64 tolerance_of(GstPoscomStereo *self) {
  GST_OBJECT_LOCK(self);
  const guint64 t = self->tolerance;
  GST_OBJECT_UNLOCK(self);
  return t;
}

// The view `other` reported a gap within the tolerance of this frame: its
// partner is known lost, no need to wait for the timeout.
static bool partner_lost(GstPoscomStereo *self, int other, const Head &h) {
  const GstClockTime g = self->last_gap_rt[other];
  return GST_CLOCK_TIME_IS_VALID(g) && GST_CLOCK_TIME_IS_VALID(h.rt) &&
         guint64(std::llabs(GST_CLOCK_DIFF(g, h.rt))) <= tolerance_of(self);
}

// A live view silent for longer than stall-warning: warn once per stall.
static void check_stall(GstPoscomStereo *self, int silent, const Head &h) {
  GST_OBJECT_LOCK(self);
  const guint64 limit = self->stall_warning;
  GST_OBJECT_UNLOCK(self);
  const GstClockTime last = self->last_arrival_rt[silent];
  if (self->stalled[silent] || limit == 0 || !GST_CLOCK_TIME_IS_VALID(h.rt) ||
      !GST_CLOCK_TIME_IS_VALID(last) || h.rt < last + limit)
    return;
  self->stalled[silent] = TRUE;
  GST_ELEMENT_WARNING(self, STREAM, FAILED,
                      ("The %s view delivered no frame for %.1f s: the "
                       "other view's frames are dropped until it resumes",
                       silent == 0 ? "left" : "right",
                       double(h.rt - last) / GST_SECOND),
                      ("check the camera and its cable"));
}

// One view ended and holds no more frames: stop (drop what the other view
// still holds, counted) or go on with the other view alone.
static GstFlowReturn view_ended(GstPoscomStereo *self, int ended,
                                const Head &rest) {
  GstAggregatorPad *pad = ended == 0 ? self->right_pad : self->left_pad;
  GST_OBJECT_LOCK(self);
  const bool go_on = self->on_view_end == GST_POSCOM_STEREO_VIEW_END_CONTINUE;
  GST_OBJECT_UNLOCK(self);
  if (!go_on) {
    while (GstBuffer *b = gst_aggregator_pad_peek_buffer(pad)) {
      const bool gap = GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_GAP) &&
                       gst_buffer_get_size(b) == 0;
      gst_buffer_unref(b);
      if (gap)
        take_gap(self, pad, peek_head(pad));
      else
        drop(self, pad, GST_POSCOM_STEREO_DROP_PARTNER_ENDED);
    }
    return GST_FLOW_EOS;
  }
  if (!self->end_warned) {
    self->end_warned = TRUE;
    GST_ELEMENT_WARNING(self, STREAM, FAILED,
                        ("The %s view ended: the %s view goes on alone (no "
                         "poses)",
                         ended == 0 ? "left" : "right",
                         ended == 0 ? "right" : "left"),
                        ("on-view-end=continue"));
  }
  if (!rest.present)
    return GST_AGGREGATOR_FLOW_NEED_DATA;
  return push_pair(self, ended != 0, ended == 0, 0);
}

static GstFlowReturn gst_poscom_stereo_aggregate(GstAggregator *agg,
                                                 gboolean timeout) {
  auto *self = GST_POSCOM_STEREO(agg);
  GstAggregatorPad *pads[2] = {self->left_pad, self->right_pad};
  Head h[2];
  for (int v = 0; v < 2; ++v) {
    h[v] = peek_head(pads[v]);
    while (h[v].present && h[v].gap) {
      take_gap(self, pads[v], h[v]);
      h[v] = peek_head(pads[v]);
    }
    if (h[v].present && GST_CLOCK_TIME_IS_VALID(h[v].rt))
      self->last_arrival_rt[v] = h[v].rt;
  }
  const bool ended[2] = {!h[0].present && gst_aggregator_pad_is_eos(pads[0]),
                         !h[1].present && gst_aggregator_pad_is_eos(pads[1])};
  if (ended[0] && ended[1])
    return GST_FLOW_EOS;
  if (ended[0] || ended[1])
    return view_ended(self, ended[0] ? 0 : 1, h[ended[0] ? 1 : 0]);
  if (!h[0].present && !h[1].present)
    return timeout ? GST_FLOW_OK : GST_AGGREGATOR_FLOW_NEED_DATA;
  if (!h[0].present || !h[1].present) {
    const int v = h[0].present ? 0 : 1;
    if (partner_lost(self, 1 - v, h[v])) {
      drop(self, pads[v], GST_POSCOM_STEREO_DROP_PARTNER_MISSING);
      return GST_FLOW_OK;
    }
    if (!timeout)
      return GST_AGGREGATOR_FLOW_NEED_DATA;
    check_stall(self, 1 - v, h[v]);
    drop(self, pads[v], GST_POSCOM_STEREO_DROP_PARTNER_LATE);
    return GST_FLOW_OK;
  }
  const GstClockTimeDiff delta = capture_delta(h[0], h[1]);
  if (guint64(std::llabs(delta)) <= tolerance_of(self))
    return push_pair(self, true, true, delta);
  // The older frame's partner never came: its next frame is already here.
  drop(self, delta < 0 ? pads[0] : pads[1],
       GST_POSCOM_STEREO_DROP_PARTNER_MISSING);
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

static void reset_counters_and_state(GstPoscomStereo *self) {
  GST_OBJECT_LOCK(self);
  self->pairs = self->single_frames = 0;
  for (int v = 0; v < 2; ++v)
    self->dropped[v] = self->missing[v] = 0;
  for (guint64 &n : self->dropped_by_reason)
    n = 0;
  self->last_delta = 0;
  GST_OBJECT_UNLOCK(self);
  for (int v = 0; v < 2; ++v) {
    self->view_info_valid[v] = FALSE;
    self->last_gap_rt[v] = self->last_arrival_rt[v] = GST_CLOCK_TIME_NONE;
    self->stalled[v] = FALSE;
  }
  self->end_warned = FALSE;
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

static void install_counter(GObjectClass *oc, guint id, const char *name,
                            const char *blurb) {
  g_object_class_install_property(
      oc, id,
      g_param_spec_uint64(
          name, name, blurb, 0, G_MAXUINT64, 0,
          GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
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
  gst_type_mark_as_plugin_api(GST_TYPE_POSCOM_STEREO_VIEW_END,
                              GstPluginAPIFlags(0));
}
