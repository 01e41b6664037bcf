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

struct _GstPoscomStereo {
  GstAggregator parent;

  GstAggregatorPad *left_pad;  /* sink_0 */
  GstAggregatorPad *right_pad; /* sink_1 */

  /* properties, under the object lock */
  guint64 tolerance;
  GstPoscomStereoMode mode;

  /* caps of each view as the aggregation thread reached them (in order
   * with the buffers, unlike the pads' current caps); that thread only */
  GstVideoInfo view_info[2];
  gboolean view_info_valid[2];

  /* statistics, under the object lock */
  guint64 pairs;
  guint64 dropped_left;
  guint64 dropped_right;
  gint64 last_delta;
};

GST_ELEMENT_REGISTER_DECLARE(poscomstereo);

G_END_DECLS
