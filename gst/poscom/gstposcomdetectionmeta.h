/* Detections of one camera view as buffer metadata (docs/json-lines.md,
 * "Detections"). Pixel coordinates are OpenCV's: (0,0) is the centre of the
 * top-left pixel, x right, y down. Plain C structs, usable from C.
 *
 * The doc comments are gtk-doc blocks: g-ir-scanner reads their annotations
 * for the GstPoscom-1.0 typelib. Bindings cannot index the C arrays of the
 * structs, so each array has an accessor (the *_get_* functions). */
#pragma once

#include <gst/gst.h>
#include <gst/poscom/poscom-prelude.h>

G_BEGIN_DECLS

/**
 * GST_POSCOM_VERTEX_COUNT:
 *
 * Vertices of a two-stripe target, in the order of docs/target.md.
 */
#define GST_POSCOM_VERTEX_COUNT 8

/**
 * GstPoscomView:
 * @GST_POSCOM_VIEW_LEFT: the left camera
 * @GST_POSCOM_VIEW_RIGHT: the right camera
 *
 * Which camera of the stereo rig an image comes from.
 */
typedef enum {
  GST_POSCOM_VIEW_LEFT = 0,
  GST_POSCOM_VIEW_RIGHT = 1,
} GstPoscomView;

/**
 * gst_poscom_view_to_string:
 * @view: a view
 *
 * Returns: (transfer none): "left" or "right".
 */
GST_POSCOM_API const gchar *gst_poscom_view_to_string(GstPoscomView view);

/**
 * GstPoscomTarget:
 * @id: catalog id, -1 when not named
 * @ratio: brightness ratio stripe / surround measured over the target's edges
 * @vertices_px: the 8 vertices (x, y) in pixels, contract order
 * @center_px: image of the target centre P0 (px)
 * @score: confidence in [0, 1]
 *
 * One target found in one image.
 */
typedef struct {
  gint id;
  gdouble ratio;
  gdouble vertices_px[GST_POSCOM_VERTEX_COUNT][2];
  gdouble center_px[2];
  gdouble score;
  /** Symmetry mark of a marked target (docs/target.md "Mark"): 0 none (a
   * plain target), 1 found (the vertices are the target's own labelling),
   * 2 hidden (the detector's half-turn rule). */
  gint mark;
} GstPoscomTarget;

/**
 * gst_poscom_target_get_vertices_px:
 * @target: a target
 *
 * Returns: (transfer none) (array fixed-size=16): the vertices as x0, y0,
 *     x1, y1, ... (px).
 */
GST_POSCOM_API const gdouble *
gst_poscom_target_get_vertices_px(const GstPoscomTarget *target);

/**
 * gst_poscom_target_get_center_px:
 * @target: a target
 *
 * Returns: (transfer none) (array fixed-size=2): the centre x, y (px).
 */
GST_POSCOM_API const gdouble *
gst_poscom_target_get_center_px(const GstPoscomTarget *target);

/**
 * GstPoscomViewDetections:
 * @view: the camera
 * @width: width of the image the coordinates refer to (px)
 * @height: height of that image (px)
 * @n_targets: length of @targets
 * @targets: (array length=n_targets): the named targets
 * @n_unidentified: length of @unidentified
 * @unidentified: (array length=n_unidentified): targets whose shape fits but
 *     whose ratio names no catalog id under the camera response the evidence
 *     supports (id -1, ratio as measured). Never paired or located: shown so
 *     that the user sees them.
 * @n_saturated: length of @saturated
 * @saturated: (array length=n_saturated): targets whose white card is
 *     saturated (id -1): found by their shape, never named. Lower the
 *     exposure or gain.
 *
 * Everything found in one image. The arrays are owned by the holder.
 */
typedef struct {
  GstPoscomView view;
  gint width;
  gint height;
  guint n_targets;
  GstPoscomTarget *targets;
  guint n_unidentified;
  GstPoscomTarget *unidentified;
  guint n_saturated;
  GstPoscomTarget *saturated;
} GstPoscomViewDetections;

/**
 * gst_poscom_view_detections_copy_into:
 * @dst: the copy (its previous contents are not freed)
 * @src: the detections to copy
 *
 * Deep copy of @src into @dst.
 */
GST_POSCOM_API void
gst_poscom_view_detections_copy_into(GstPoscomViewDetections *dst,
                                     const GstPoscomViewDetections *src);
/**
 * gst_poscom_view_detections_clear:
 * @dets: detections
 *
 * Free the target arrays and zero the struct.
 */
GST_POSCOM_API void
gst_poscom_view_detections_clear(GstPoscomViewDetections *dets);
/**
 * gst_poscom_view_detections_scale:
 * @dets: detections
 * @new_width: width of the new image (px)
 * @new_height: height of the new image (px)
 *
 * Map every pixel coordinate to an image of @new_width x @new_height with the
 * pixel-centre convention: x' = (x + 0.5) * new_width / width - 0.5.
 */
GST_POSCOM_API void
gst_poscom_view_detections_scale(GstPoscomViewDetections *dets, gint new_width,
                                 gint new_height);

/**
 * gst_poscom_view_detections_get_target:
 * @dets: detections
 * @index: 0 .. n_targets - 1
 *
 * Returns: (transfer none) (nullable): named target @index, %NULL when out
 *     of range.
 */
GST_POSCOM_API const GstPoscomTarget *
gst_poscom_view_detections_get_target(const GstPoscomViewDetections *dets,
                                      guint index);
/**
 * gst_poscom_view_detections_get_unidentified:
 * @dets: detections
 * @index: 0 .. n_unidentified - 1
 *
 * Returns: (transfer none) (nullable): unidentified target @index, %NULL
 *     when out of range.
 */
GST_POSCOM_API const GstPoscomTarget *
gst_poscom_view_detections_get_unidentified(const GstPoscomViewDetections *dets,
                                            guint index);
/**
 * gst_poscom_view_detections_get_saturated:
 * @dets: detections
 * @index: 0 .. n_saturated - 1
 *
 * Returns: (transfer none) (nullable): saturated target @index, %NULL when
 *     out of range.
 */
GST_POSCOM_API const GstPoscomTarget *
gst_poscom_view_detections_get_saturated(const GstPoscomViewDetections *dets,
                                         guint index);

/**
 * GstPoscomDetectionMeta:
 * @meta: the parent #GstMeta
 * @frame: frame counter of the element that attached the meta
 * @detections: the detections
 *
 * Detections of one view attached to the buffer of that view.
 */
typedef struct {
  GstMeta meta;
  guint64 frame;
  GstPoscomViewDetections detections;
} GstPoscomDetectionMeta;

GST_POSCOM_API GType gst_poscom_detection_meta_api_get_type(void);
#define GST_POSCOM_DETECTION_META_API_TYPE                                     \
  (gst_poscom_detection_meta_api_get_type())

/**
 * gst_poscom_detection_meta_get_info:
 *
 * Returns: (transfer none): the registration of the meta.
 */
GST_POSCOM_API const GstMetaInfo *gst_poscom_detection_meta_get_info(void);
#define GST_POSCOM_DETECTION_META_INFO (gst_poscom_detection_meta_get_info())

/**
 * gst_buffer_add_poscom_detection_meta:
 * @buffer: a writable buffer
 * @view: the camera
 * @width: image width (px)
 * @height: image height (px)
 * @targets: (array length=n_targets) (nullable): the named targets (copied)
 * @n_targets: length of @targets
 * @frame: frame counter
 *
 * Attach detections.
 *
 * Returns: (transfer none) (nullable): the meta, %NULL on failure.
 */
GST_POSCOM_API GstPoscomDetectionMeta *gst_buffer_add_poscom_detection_meta(
    GstBuffer *buffer, GstPoscomView view, gint width, gint height,
    const GstPoscomTarget *targets, guint n_targets, guint64 frame);
/**
 * gst_buffer_add_poscom_view_detections_meta:
 * @buffer: a writable buffer
 * @detections: what to attach (deep copy)
 * @frame: frame counter
 *
 * Attach all of @detections (named, unidentified and saturated targets).
 *
 * Returns: (transfer none) (nullable): the meta, %NULL on failure.
 */
GST_POSCOM_API GstPoscomDetectionMeta *
gst_buffer_add_poscom_view_detections_meta(
    GstBuffer *buffer, const GstPoscomViewDetections *detections,
    guint64 frame);

/**
 * gst_buffer_get_poscom_detection_meta:
 * @buffer: a buffer
 *
 * Returns: (transfer none) (nullable): the detection meta of the buffer, or
 *     %NULL.
 */
GST_POSCOM_API GstPoscomDetectionMeta *
gst_buffer_get_poscom_detection_meta(GstBuffer *buffer);

/**
 * gst_poscom_detection_meta_get_detections:
 * @meta: a detection meta
 *
 * Returns: (transfer none): the detections of @meta (for bindings, which
 *     may not read an embedded struct field).
 */
GST_POSCOM_API const GstPoscomViewDetections *
gst_poscom_detection_meta_get_detections(const GstPoscomDetectionMeta *meta);

/**
 * gst_poscom_view_detections_to_json:
 * @dets: detections
 * @frame: frame counter
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE (written as null)
 *
 * Returns: (transfer full): one JSON line (no newline) of the detections
 *     contract. Free with g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_view_detections_to_json(const GstPoscomViewDetections *dets,
                                   guint64 frame, GstClockTime pts);
/**
 * gst_poscom_detection_meta_to_json:
 * @meta: a detection meta
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE (written as null)
 *
 * Returns: (transfer full): one JSON line (no newline) of the detections
 *     contract. Free with g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_detection_meta_to_json(const GstPoscomDetectionMeta *meta,
                                  GstClockTime pts);
/**
 * gst_poscom_view_detections_to_json_at:
 * @dets: detections
 * @frame: frame counter
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE
 * @capture_utc_ns: wall-clock capture time in ns since 1970-01-01 UTC, or -1
 *     (written as null)
 *
 * The same as gst_poscom_view_detections_to_json() with "capture_utc".
 *
 * Returns: (transfer full): one JSON line. Free with g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_view_detections_to_json_at(const GstPoscomViewDetections *dets,
                                      guint64 frame, GstClockTime pts,
                                      gint64 capture_utc_ns);
/**
 * gst_poscom_detection_meta_to_json_at:
 * @meta: a detection meta
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE
 * @capture_utc_ns: wall-clock capture time in ns since 1970-01-01 UTC, or -1
 *
 * Returns: (transfer full): one JSON line with "capture_utc". Free with
 *     g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_detection_meta_to_json_at(const GstPoscomDetectionMeta *meta,
                                     GstClockTime pts, gint64 capture_utc_ns);

/**
 * gst_poscom_target_to_structure:
 * @target: a target
 *
 * Returns: (transfer full): "poscom-target": id, ratio, vertices (array of 16
 *     doubles x0,y0,..), center-x, center-y, score.
 */
GST_POSCOM_API GstStructure *
gst_poscom_target_to_structure(const GstPoscomTarget *target);
/**
 * gst_poscom_view_detections_to_structure:
 * @dets: detections
 * @frame: frame counter
 *
 * Returns: (transfer full): "poscom-detections": view, width, height, frame,
 *     targets, unidentified-targets and saturated-targets (arrays of
 *     "poscom-target" structures; the last two have id -1).
 */
GST_POSCOM_API GstStructure *
gst_poscom_view_detections_to_structure(const GstPoscomViewDetections *dets,
                                        guint64 frame);
/**
 * gst_poscom_detection_meta_to_structure:
 * @meta: a detection meta
 *
 * Returns: (transfer full): the "poscom-detections" structure of @meta.
 */
GST_POSCOM_API GstStructure *
gst_poscom_detection_meta_to_structure(const GstPoscomDetectionMeta *meta);

G_END_DECLS
