#pragma once

#include <gst/base/gstaggregator.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>
#include <gst/video/video.h>

G_BEGIN_DECLS

#define GST_TYPE_POSCOM_STEREO (gst_poscom_stereo_get_type())
G_DECLARE_FINAL_TYPE(GstPoscomStereo, gst_poscom_stereo, GST, POSCOM_STEREO,
                     GstAggregator)

/** What poscomstereo outputs. */
typedef enum {
  GST_POSCOM_STEREO_MODE_SIDE_BY_SIDE = 0,
  GST_POSCOM_STEREO_MODE_LEFT = 1,
} GstPoscomStereoMode;

#define GST_TYPE_POSCOM_STEREO_MODE (gst_poscom_stereo_mode_get_type())
GType gst_poscom_stereo_mode_get_type(void);

/** What poscomstereo does when one view ends (EOS) while the other goes on. */
typedef enum {
  GST_POSCOM_STEREO_VIEW_END_STOP = 0,
  GST_POSCOM_STEREO_VIEW_END_CONTINUE = 1,
} GstPoscomStereoViewEnd;

#define GST_TYPE_POSCOM_STEREO_VIEW_END (gst_poscom_stereo_view_end_get_type())
GType gst_poscom_stereo_view_end_get_type(void);

/** Why a frame that arrived found no partner. */
typedef enum {
  GST_POSCOM_STEREO_DROP_PARTNER_MISSING = 0, /* gap, or the next frame came */
  GST_POSCOM_STEREO_DROP_PARTNER_LATE = 1,    /* not within the latency */
  GST_POSCOM_STEREO_DROP_PARTNER_ENDED = 2,   /* the other view ended */
  GST_POSCOM_STEREO_DROP_REASONS = 3,
} GstPoscomStereoDropReason;

struct _GstPoscomStereo {
  GstAggregator parent;

  GstAggregatorPad *left_pad;  /* sink_0 */
  GstAggregatorPad *right_pad; /* sink_1 */

  /* properties, under the object lock */
  guint64 tolerance;
  GstPoscomStereoMode mode;
  GstPoscomStereoViewEnd on_view_end;
  guint64 stall_warning;

  /* caps of each view as the aggregation thread reached them (in order
   * with the buffers, unlike the pads' current caps); that thread only */
  GstVideoInfo view_info[2];
  gboolean view_info_valid[2];
  /* pairing state; that thread only */
  GstClockTime last_gap_rt[2];     /* running time of the latest gap */
  GstClockTime last_arrival_rt[2]; /* running time of the latest frame */
  gboolean stalled[2];             /* a stall warning was posted */
  gboolean end_warned;

  /* statistics, under the object lock */
  guint64 pairs;
  guint64 dropped[2]; /* frames that arrived and found no partner */
  guint64 missing[2]; /* gaps: frames the view did not deliver */
  guint64 dropped_by_reason[GST_POSCOM_STEREO_DROP_REASONS];
  guint64 single_frames; /* output without a partner (on-view-end=continue) */
  gint64 last_delta;
};

GST_ELEMENT_REGISTER_DECLARE(poscomstereo);

G_END_DECLS
