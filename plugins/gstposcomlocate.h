#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>

G_BEGIN_DECLS

#define GST_TYPE_POSCOM_LOCATE (gst_poscom_locate_get_type())
G_DECLARE_FINAL_TYPE(GstPoscomLocate, gst_poscom_locate, GST, POSCOM_LOCATE,
                     GstBaseTransform)

typedef struct _GstPoscomLocateState GstPoscomLocateState;

struct _GstPoscomLocate {
  GstBaseTransform parent;

  /* properties, under the object lock */
  gchar *calibration;
  gchar *catalog;
  gchar *world_map;
  gchar *reference;
  gchar *handeye;
  const gchar *rig; /* interned; NULL: not named */
  gdouble max_rms_mm;
  gdouble max_reprojection_px;
  gboolean post_messages;
  guint64 processing_latency; /* ns */
  gboolean continuity;

  /* statistics, under the object lock */
  guint64 frames;
  guint64 located;
  guint64 rejected;
  guint64 unmatched; /* left-view targets without a right partner */
  gdouble last_rms_mm;

  /* C++ state (locator), created in init, deleted in finalize */
  GstPoscomLocateState *state;
};

GST_ELEMENT_REGISTER_DECLARE(poscomlocate);

G_END_DECLS
