/* A stereo pair as buffer metadata: both views' detections, when each view
 * was captured and which targets correspond (paired by id). */
#pragma once

#include <gst/gst.h>
#include <gst/poscom/gstposcomdetectionmeta.h>
#include <gst/poscom/poscom-prelude.h>

G_BEGIN_DECLS

/**
 * GstPoscomPair:
 * @left: index into views[0].targets (left)
 * @right: index into views[1].targets (right)
 *
 * Two detections of one target.
 */
typedef struct {
  guint left;
  guint right;
} GstPoscomPair;

/**
 * GstPoscomStereoMeta:
 * @meta: the parent #GstMeta
 * @frame: pair counter of the element that paired the views
 * @views: views[GST_POSCOM_VIEW_LEFT], views[GST_POSCOM_VIEW_RIGHT]
 * @pts: PTS of each input buffer (in its own segment)
 * @running_time_delta: running time of left minus running time of right (ns)
 * @n_pairs: length of @pairs
 * @pairs: (array length=n_pairs): the corresponding targets
 * @side_by_side: %TRUE when the buffer holds both views side by side (right
 *     view at x offset views[0].width); %FALSE when it holds the left view
 *     only.
 *
 * A stereo pair of views.
 */
typedef struct {
  GstMeta meta;
  guint64 frame;
  GstPoscomViewDetections views[2];
  GstClockTime pts[2];
  GstClockTimeDiff running_time_delta;
  guint n_pairs;
  GstPoscomPair *pairs;
  gboolean side_by_side;
} GstPoscomStereoMeta;

GST_POSCOM_API GType gst_poscom_stereo_meta_api_get_type(void);
#define GST_POSCOM_STEREO_META_API_TYPE (gst_poscom_stereo_meta_api_get_type())

/**
 * gst_poscom_stereo_meta_get_info:
 *
 * Returns: (transfer none): the registration of the meta.
 */
GST_POSCOM_API const GstMetaInfo *gst_poscom_stereo_meta_get_info(void);
#define GST_POSCOM_STEREO_META_INFO (gst_poscom_stereo_meta_get_info())

/**
 * gst_buffer_add_poscom_stereo_meta:
 * @buffer: a writable buffer
 * @frame: pair counter
 * @left: (nullable): detections of the left view (copied), %NULL: none
 * @right: (nullable): detections of the right view (copied), %NULL: none
 * @pts_left: PTS of the left buffer
 * @pts_right: PTS of the right buffer
 * @running_time_delta: running time of left minus right (ns)
 * @pairs: (array length=n_pairs) (nullable): the pairs (copied)
 * @n_pairs: length of @pairs
 * @side_by_side: whether the buffer holds both views side by side
 *
 * Attach a stereo pair.
 *
 * Returns: (transfer none) (nullable): the meta, %NULL on failure.
 */
GST_POSCOM_API GstPoscomStereoMeta *gst_buffer_add_poscom_stereo_meta(
    GstBuffer *buffer, guint64 frame, const GstPoscomViewDetections *left,
    const GstPoscomViewDetections *right, GstClockTime pts_left,
    GstClockTime pts_right, GstClockTimeDiff running_time_delta,
    const GstPoscomPair *pairs, guint n_pairs, gboolean side_by_side);

/**
 * gst_buffer_get_poscom_stereo_meta:
 * @buffer: a buffer
 *
 * Returns: (transfer none) (nullable): the stereo meta of the buffer, or
 *     %NULL.
 */
GST_POSCOM_API GstPoscomStereoMeta *
gst_buffer_get_poscom_stereo_meta(GstBuffer *buffer);

/**
 * gst_poscom_stereo_meta_get_view:
 * @meta: a stereo meta
 * @view: which view
 *
 * Returns: (transfer none): the detections of @view.
 */
GST_POSCOM_API const GstPoscomViewDetections *
gst_poscom_stereo_meta_get_view(const GstPoscomStereoMeta *meta,
                                GstPoscomView view);
/**
 * gst_poscom_stereo_meta_get_pts:
 * @meta: a stereo meta
 * @view: which view
 *
 * Returns: the PTS of the input buffer of @view.
 */
GST_POSCOM_API GstClockTime gst_poscom_stereo_meta_get_pts(
    const GstPoscomStereoMeta *meta, GstPoscomView view);
/**
 * gst_poscom_stereo_meta_get_pair:
 * @meta: a stereo meta
 * @index: 0 .. n_pairs - 1
 * @left: (out) (optional): index into the left view's targets
 * @right: (out) (optional): index into the right view's targets
 *
 * Returns: %FALSE when @index is out of range.
 */
GST_POSCOM_API gboolean gst_poscom_stereo_meta_get_pair(
    const GstPoscomStereoMeta *meta, guint index, guint *left, guint *right);

/**
 * gst_poscom_stereo_meta_to_json:
 * @meta: a stereo meta
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE
 *
 * Returns: (transfer full): two JSON lines (left, then right, separated by
 *     '\n', no final newline) of the detections contract. Free with g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_stereo_meta_to_json(const GstPoscomStereoMeta *meta,
                               GstClockTime pts);
/**
 * gst_poscom_stereo_meta_to_json_at:
 * @meta: a stereo meta
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE
 * @capture_utc_ns: ns since 1970-01-01 UTC, or -1 (written as null)
 *
 * Returns: (transfer full): the same with "capture_utc". Free with g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_stereo_meta_to_json_at(const GstPoscomStereoMeta *meta,
                                  GstClockTime pts, gint64 capture_utc_ns);

/**
 * gst_poscom_stereo_meta_to_structure:
 * @meta: a stereo meta
 *
 * Returns: (transfer full): "poscom-stereo": frame, left and right
 *     ("poscom-detections"), pts-left, pts-right, running-time-delta,
 *     side-by-side, pairs (array of [l, r]).
 */
GST_POSCOM_API GstStructure *
gst_poscom_stereo_meta_to_structure(const GstPoscomStereoMeta *meta);

G_END_DECLS
