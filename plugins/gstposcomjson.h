#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>

G_BEGIN_DECLS

#define GST_TYPE_POSCOM_JSON (gst_poscom_json_get_type())
G_DECLARE_FINAL_TYPE(GstPoscomJson, gst_poscom_json, GST, POSCOM_JSON,
                     GstBaseTransform)

/** Which metadata poscomjson writes. */
typedef enum {
  GST_POSCOM_JSON_WHAT_AUTO = 0,
  GST_POSCOM_JSON_WHAT_DETECTIONS = 1,
  GST_POSCOM_JSON_WHAT_POSES = 2,
  GST_POSCOM_JSON_WHAT_ALL = 3,
} GstPoscomJsonWhat;

#define GST_TYPE_POSCOM_JSON_WHAT (gst_poscom_json_what_get_type())
GType gst_poscom_json_what_get_type(void);

struct _GstPoscomJson {
  GstBaseTransform parent;

  /* properties, under the object lock */
  GstPoscomJsonWhat what;

  /* statistics, under the object lock */
  guint64 lines;
  guint64 skipped;

  /* streaming thread only: wall clock minus pipeline clock (ns), sampled
   * once per clock, for "capture_utc" without a reference timestamp */
  GstClock *utc_clock;
  gint64 utc_minus_clock_ns;
};

GST_ELEMENT_REGISTER_DECLARE(poscomjson);

G_END_DECLS
