/* A stereo pair as buffer metadata: both views' detections, when each view
 * was captured and which targets correspond (paired by id). */
#pragma once

#include <gst/gst.h>
#include <gst/poscom/gstposcomdetectionmeta.h>
#include <gst/poscom/poscom-prelude.h>

G_BEGIN_DECLS

/** Indices into views[0].targets (left) and views[1].targets (right). */
typedef struct {
  guint left;
  guint right;
} GstPoscomPair;

typedef struct {
  GstMeta meta;
  /** Pair counter of the element that paired the views. */
  guint64 frame;
  /** views[GST_POSCOM_VIEW_LEFT], views[GST_POSCOM_VIEW_RIGHT]. */
  GstPoscomViewDetections views[2];
  /** PTS of each input buffer (in its own segment). */
  GstClockTime pts[2];
  /** Running time of left minus running time of right (ns). */
  GstClockTimeDiff running_time_delta;
  guint n_pairs;
  GstPoscomPair *pairs;
  /** TRUE when the buffer holds both views side by side (right view at x
   * offset views[0].width); FALSE when it holds the left view only. */
  gboolean side_by_side;
} GstPoscomStereoMeta;

GST_POSCOM_API GType gst_poscom_stereo_meta_api_get_type(void);
#define GST_POSCOM_STEREO_META_API_TYPE (gst_poscom_stereo_meta_api_get_type())

GST_POSCOM_API const GstMetaInfo *gst_poscom_stereo_meta_get_info(void);
#define GST_POSCOM_STEREO_META_INFO (gst_poscom_stereo_meta_get_info())

/** Attach a stereo pair; left/right and pairs are copied (either view may be
 * NULL: no detections). */
GST_POSCOM_API GstPoscomStereoMeta *gst_buffer_add_poscom_stereo_meta(
    GstBuffer *buffer, guint64 frame, const GstPoscomViewDetections *left,
    const GstPoscomViewDetections *right, GstClockTime pts_left,
    GstClockTime pts_right, GstClockTimeDiff running_time_delta,
    const GstPoscomPair *pairs, guint n_pairs, gboolean side_by_side);

GST_POSCOM_API GstPoscomStereoMeta *
gst_buffer_get_poscom_stereo_meta(GstBuffer *buffer);

/** Two JSON lines (left, then right, separated by '\n', no final newline)
 * of the detections contract. Free with g_free(). */
GST_POSCOM_API gchar *
gst_poscom_stereo_meta_to_json(const GstPoscomStereoMeta *meta,
                               GstClockTime pts);
/** The same with "capture_utc" (ns since 1970-01-01 UTC, or -1: null). */
GST_POSCOM_API gchar *
gst_poscom_stereo_meta_to_json_at(const GstPoscomStereoMeta *meta,
                                  GstClockTime pts, gint64 capture_utc_ns);

/** "poscom-stereo": frame, left and right ("poscom-detections"), pts-left,
 * pts-right, running-time-delta, side-by-side, pairs (array of [l, r]). */
GST_POSCOM_API GstStructure *
gst_poscom_stereo_meta_to_structure(const GstPoscomStereoMeta *meta);

G_END_DECLS
