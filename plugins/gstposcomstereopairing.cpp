#include "gstposcomstereopairing.h"

#include <cstdlib>
#include <initializer_list>

#define GST_CAT_DEFAULT gst_poscom_stereo_debug

namespace poscom::gstelement {

namespace {

int view_index(GstPoscomStereo *self, GstAggregatorPad *pad) {
  return pad == self->left_pad ? 0 : 1;
}

GstClockTime running_time(GstAggregatorPad *pad, GstBuffer *buf) {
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

Head peek_head(GstAggregatorPad *pad) {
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
GstClockTimeDiff capture_delta(const Head &l, const Head &r) {
  if (GST_CLOCK_TIME_IS_VALID(l.reference) &&
      GST_CLOCK_TIME_IS_VALID(r.reference))
    return GST_CLOCK_DIFF(r.reference, l.reference);
  if (GST_CLOCK_TIME_IS_VALID(l.rt) && GST_CLOCK_TIME_IS_VALID(r.rt))
    return GST_CLOCK_DIFF(r.rt, l.rt);
  return 0;
}

const char *drop_reason_name(GstPoscomStereoDropReason r) {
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
void drop(GstPoscomStereo *self, GstAggregatorPad *pad,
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
void take_gap(GstPoscomStereo *self, GstAggregatorPad *pad, const Head &h) {
  const int v = view_index(self, pad);
  gst_aggregator_pad_drop_buffer(pad);
  self->last_gap_rt[v] = h.rt;
  GST_OBJECT_LOCK(self);
  self->missing[v]++;
  GST_OBJECT_UNLOCK(self);
  GST_DEBUG_OBJECT(pad, "gap at %" GST_TIME_FORMAT, GST_TIME_ARGS(h.rt));
}

guint64 tolerance_of(GstPoscomStereo *self) {
  GST_OBJECT_LOCK(self);
  const guint64 t = self->tolerance;
  GST_OBJECT_UNLOCK(self);
  return t;
}

// The view `other` reported a gap within the tolerance of this frame: its
// partner is known lost, no need to wait for the timeout.
bool partner_lost(GstPoscomStereo *self, int other, const Head &h) {
  const GstClockTime g = self->last_gap_rt[other];
  return GST_CLOCK_TIME_IS_VALID(g) && GST_CLOCK_TIME_IS_VALID(h.rt) &&
         guint64(std::llabs(GST_CLOCK_DIFF(g, h.rt))) <= tolerance_of(self);
}

// A live view silent for longer than stall-warning: warn once per stall.
void check_stall(GstPoscomStereo *self, int silent, const Head &h) {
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

StereoChoice return_flow(GstFlowReturn flow) {
  StereoChoice c;
  c.flow = flow;
  return c;
}

StereoChoice output(bool use_left, bool use_right, GstClockTimeDiff delta) {
  StereoChoice c;
  c.output = true;
  c.use_left = use_left;
  c.use_right = use_right;
  c.delta = delta;
  return c;
}

// One view ended and holds no more frames: stop (drop what the other view
// still holds, counted) or go on with the other view alone.
StereoChoice view_ended(GstPoscomStereo *self, int ended, const Head &rest) {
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
    return return_flow(GST_FLOW_EOS);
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
    return return_flow(GST_AGGREGATOR_FLOW_NEED_DATA);
  return output(ended != 0, ended == 0, 0);
}

} // namespace

StereoChoice choose_stereo_pair(GstPoscomStereo *self, gboolean timeout) {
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
    return return_flow(GST_FLOW_EOS);
  if (ended[0] || ended[1])
    return view_ended(self, ended[0] ? 0 : 1, h[ended[0] ? 1 : 0]);
  if (!h[0].present && !h[1].present)
    return return_flow(timeout ? GST_FLOW_OK : GST_AGGREGATOR_FLOW_NEED_DATA);
  if (!h[0].present || !h[1].present) {
    const int v = h[0].present ? 0 : 1;
    if (partner_lost(self, 1 - v, h[v])) {
      drop(self, pads[v], GST_POSCOM_STEREO_DROP_PARTNER_MISSING);
      return return_flow(GST_FLOW_OK);
    }
    if (!timeout)
      return return_flow(GST_AGGREGATOR_FLOW_NEED_DATA);
    check_stall(self, 1 - v, h[v]);
    drop(self, pads[v], GST_POSCOM_STEREO_DROP_PARTNER_LATE);
    return return_flow(GST_FLOW_OK);
  }
  const GstClockTimeDiff delta = capture_delta(h[0], h[1]);
  if (guint64(std::llabs(delta)) <= tolerance_of(self))
    return output(true, true, delta);
  // The older frame's partner never came: its next frame is already here.
  drop(self, delta < 0 ? pads[0] : pads[1],
       GST_POSCOM_STEREO_DROP_PARTNER_MISSING);
  return return_flow(GST_FLOW_OK);
}

guint64 count_stereo_output(GstPoscomStereo *self, bool pair,
                            GstClockTimeDiff delta) {
  GST_OBJECT_LOCK(self);
  const guint64 frame = self->pairs + self->single_frames;
  if (pair) {
    self->pairs++;
    self->last_delta = delta;
  } else {
    self->single_frames++;
  }
  GST_OBJECT_UNLOCK(self);
  if (pair)
    for (int v = 0; v < 2; ++v)
      if (self->stalled[v]) {
        self->stalled[v] = FALSE;
        GST_ELEMENT_INFO(self, STREAM, FAILED,
                         ("The %s view delivers frames again: pairing resumed",
                          v == 0 ? "left" : "right"),
                         (nullptr));
      }
  return frame;
}

GstClockTime earliest_head_time(GstPoscomStereo *self) {
  GstClockTime next = GST_CLOCK_TIME_NONE;
  for (GstAggregatorPad *pad : {self->left_pad, self->right_pad}) {
    const Head h = peek_head(pad);
    if (h.present && GST_CLOCK_TIME_IS_VALID(h.rt) &&
        (!GST_CLOCK_TIME_IS_VALID(next) || h.rt < next))
      next = h.rt;
  }
  return next;
}

void reset_stereo_pairing(GstPoscomStereo *self) {
  GST_OBJECT_LOCK(self);
  self->pairs = self->single_frames = 0;
  for (int v = 0; v < 2; ++v)
    self->dropped[v] = self->missing[v] = 0;
  for (guint64 &n : self->dropped_by_reason)
    n = 0;
  self->last_delta = 0;
  GST_OBJECT_UNLOCK(self);
  for (int v = 0; v < 2; ++v) {
    self->last_gap_rt[v] = self->last_arrival_rt[v] = GST_CLOCK_TIME_NONE;
    self->stalled[v] = FALSE;
  }
  self->end_warned = FALSE;
}

} // namespace poscom::gstelement
