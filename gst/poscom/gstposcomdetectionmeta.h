/* Detections of one camera view as buffer metadata (docs/json-lines.md,
 * "Detections"). Pixel coordinates are OpenCV's: (0,0) is the centre of the
 * top-left pixel, x right, y down. Plain C structs, usable from C. */
#pragma once

#include <gst/gst.h>
#include <gst/poscom/poscom-prelude.h>

G_BEGIN_DECLS

/** Vertices of a two-stripe target, in the order of docs/target.md. */
#define GST_POSCOM_VERTEX_COUNT 8

/** Which camera of the stereo rig an image comes from. */
typedef enum {
  GST_POSCOM_VIEW_LEFT = 0,
  GST_POSCOM_VIEW_RIGHT = 1,
} GstPoscomView;

/** "left" or "right". */
GST_POSCOM_API const gchar *gst_poscom_view_to_string(GstPoscomView view);

/** One target found in one image. */
typedef struct {
  gint id;
  /** Brightness ratio stripe / surround measured over the target's edges. */
  gdouble ratio;
  /** The 8 vertices (x, y) in pixels, contract order. */
  gdouble vertices_px[GST_POSCOM_VERTEX_COUNT][2];
  /** Image of the target centre P0 (px). */
  gdouble center_px[2];
  /** Confidence in [0, 1]. */
  gdouble score;
  /** Symmetry mark of a marked target (docs/target.md "Mark"): 0 none (a
   * plain target), 1 found (the vertices are the target's own labelling),
   * 2 hidden (the detector's half-turn rule). */
  gint mark;
} GstPoscomTarget;

/** Everything found in one image. The arrays are owned by the holder. */
typedef struct {
  GstPoscomView view;
  /** Size of the image the coordinates refer to (px). */
  gint width;
  gint height;
  guint n_targets;
  GstPoscomTarget *targets;
  /** Targets whose shape fits but whose ratio names no catalog id under the
   * camera response the evidence supports (id -1, ratio as measured). Never
   * paired or located: shown so that the user sees them. */
  guint n_unidentified;
  GstPoscomTarget *unidentified;
  /** Targets whose white card is saturated (id -1): found by their shape,
   * never named. Lower the exposure or gain. */
  guint n_saturated;
  GstPoscomTarget *saturated;
} GstPoscomViewDetections;

/** Deep copy of `src` into `dst` (whose previous contents are not freed). */
GST_POSCOM_API void
gst_poscom_view_detections_copy_into(GstPoscomViewDetections *dst,
                                     const GstPoscomViewDetections *src);
/** Free the target array and zero the struct. */
GST_POSCOM_API void
gst_poscom_view_detections_clear(GstPoscomViewDetections *dets);
/** Map every pixel coordinate to an image of new_width x new_height with the
 * pixel-centre convention: x' = (x + 0.5) * new_width / width - 0.5. */
GST_POSCOM_API void
gst_poscom_view_detections_scale(GstPoscomViewDetections *dets, gint new_width,
                                 gint new_height);

/** Detections of one view attached to the buffer of that view. */
typedef struct {
  GstMeta meta;
  /** Frame counter of the element that attached the meta. */
  guint64 frame;
  GstPoscomViewDetections detections;
} GstPoscomDetectionMeta;

GST_POSCOM_API GType gst_poscom_detection_meta_api_get_type(void);
#define GST_POSCOM_DETECTION_META_API_TYPE                                     \
  (gst_poscom_detection_meta_api_get_type())

GST_POSCOM_API const GstMetaInfo *gst_poscom_detection_meta_get_info(void);
#define GST_POSCOM_DETECTION_META_INFO (gst_poscom_detection_meta_get_info())

/** Attach detections (the targets are copied). The buffer must be writable. */
GST_POSCOM_API GstPoscomDetectionMeta *gst_buffer_add_poscom_detection_meta(
    GstBuffer *buffer, GstPoscomView view, gint width, gint height,
    const GstPoscomTarget *targets, guint n_targets, guint64 frame);
/** Attach all of @detections (named, unidentified and saturated targets;
 * deep copy). The buffer must be writable. */
GST_POSCOM_API GstPoscomDetectionMeta *
gst_buffer_add_poscom_view_detections_meta(
    GstBuffer *buffer, const GstPoscomViewDetections *detections,
    guint64 frame);

/** The detection meta of the buffer, or NULL. */
GST_POSCOM_API GstPoscomDetectionMeta *
gst_buffer_get_poscom_detection_meta(GstBuffer *buffer);

/** One JSON line (no newline) of the detections contract; pts may be
 * GST_CLOCK_TIME_NONE (written as null). Free with g_free(). */
GST_POSCOM_API gchar *
gst_poscom_view_detections_to_json(const GstPoscomViewDetections *dets,
                                   guint64 frame, GstClockTime pts);
GST_POSCOM_API gchar *
gst_poscom_detection_meta_to_json(const GstPoscomDetectionMeta *meta,
                                  GstClockTime pts);
/** The same with "capture_utc": @capture_utc_ns is the wall-clock capture
 * time in ns since 1970-01-01 UTC, or -1 (written as null). */
GST_POSCOM_API gchar *
gst_poscom_view_detections_to_json_at(const GstPoscomViewDetections *dets,
                                      guint64 frame, GstClockTime pts,
                                      gint64 capture_utc_ns);
GST_POSCOM_API gchar *
gst_poscom_detection_meta_to_json_at(const GstPoscomDetectionMeta *meta,
                                     GstClockTime pts, gint64 capture_utc_ns);

/** "poscom-target": id, ratio, vertices (array of 16 doubles x0,y0,..),
 * center-x, center-y, score. */
GST_POSCOM_API GstStructure *
gst_poscom_target_to_structure(const GstPoscomTarget *target);
/** "poscom-detections": view, width, height, frame, targets,
 * unidentified-targets and saturated-targets (arrays of "poscom-target"
 * structures; the last two have id -1). */
GST_POSCOM_API GstStructure *
gst_poscom_view_detections_to_structure(const GstPoscomViewDetections *dets,
                                        guint64 frame);
GST_POSCOM_API GstStructure *
gst_poscom_detection_meta_to_structure(const GstPoscomDetectionMeta *meta);

G_END_DECLS
