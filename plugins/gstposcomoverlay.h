#pragma once

#include <gst/gst.h>
#include <gst/poscom/poscom.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_POSCOM_OVERLAY (gst_poscom_overlay_get_type())
G_DECLARE_FINAL_TYPE(GstPoscomOverlay, gst_poscom_overlay, GST, POSCOM_OVERLAY,
                     GstVideoFilter)

typedef struct _GstPoscomOverlayState GstPoscomOverlayState;

struct _GstPoscomOverlay {
  GstVideoFilter parent;

  /* properties, under the object lock */
  gchar *calibration;
  gdouble axis_length_mm;
  gint line_width;
  gdouble font_scale;
  gboolean draw_text;

  /* statistics, under the object lock */
  guint64 frames;
  guint64 targets_drawn;
  guint64 poses_drawn;
  guint64 unnamed_drawn;

  /* C++ state (calibration), created in init, deleted in finalize */
  GstPoscomOverlayState *state;
};

GST_ELEMENT_REGISTER_DECLARE(poscomoverlay);

G_END_DECLS
