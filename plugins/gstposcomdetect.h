#pragma once

#include <gst/gst.h>
#include <gst/poscom/poscom.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

/**
 * GstPoscomResponseMode:
 * @GST_POSCOM_RESPONSE_AUTO: estimated from the targets in view
 * @GST_POSCOM_RESPONSE_FIXED: the gamma, black-level and white-level set
 */
typedef enum {
  GST_POSCOM_RESPONSE_AUTO,
  GST_POSCOM_RESPONSE_FIXED,
} GstPoscomResponseMode;

#define GST_TYPE_POSCOM_RESPONSE_MODE (gst_poscom_response_mode_get_type())
GType gst_poscom_response_mode_get_type(void);

#define GST_TYPE_POSCOM_DETECT (gst_poscom_detect_get_type())
G_DECLARE_FINAL_TYPE(GstPoscomDetect, gst_poscom_detect, GST, POSCOM_DETECT,
                     GstVideoFilter)

typedef struct _GstPoscomDetectState GstPoscomDetectState;

struct _GstPoscomDetect {
  GstVideoFilter parent;

  /* properties, under the object lock */
  gchar *catalog;
  gchar *calibration;
  gchar *response_file;
  GstPoscomView view;
  GstPoscomResponseMode response;
  gdouble gamma;
  gdouble black_level;
  gdouble white_level;
  gint scan_spacing;
  gdouble min_gradient;
  gboolean post_messages;
  gint64 processing_latency; /* ns; -1: from the frame size */
  gboolean tracking;
  gint full_scan_period;
  gint threads;

  /* statistics, under the object lock */
  guint64 frames;
  guint64 targets;
  guint64 rejections;
  guint64 truncated_frames;
  gdouble last_detect_ms;
  guint64 unidentified;
  guint64 saturated;
  guint64 dim;
  gdouble estimated_gamma;       /* response=auto */
  gdouble estimated_black_level; /* DN */
  gboolean response_established;
  guint64 tracked_frames;   /* detected in the tracks' regions only */
  guint64 full_scan_frames; /* detected in full */

  /* C++ state (detector), created in init, deleted in finalize */
  GstPoscomDetectState *state;
};

GST_ELEMENT_REGISTER_DECLARE(poscomdetect);

G_END_DECLS
