/* 6-DoF poses of one stereo frame as buffer metadata (docs/json-lines.md,
 * "Poses"). Millimetres; rotation is target frame -> reference, row-major. */
#pragma once

#include <gst/gst.h>
#include <gst/poscom/gstposcomdetectionmeta.h>
#include <gst/poscom/poscom-prelude.h>

G_BEGIN_DECLS

typedef struct {
  gint id;
  /** Target centre P0 in the reference frame (mm). */
  gdouble position_mm[3];
  /** Target frame -> reference, row-major. */
  gdouble rotation[9];
  /** The 8 triangulated vertices in the reference frame (mm). */
  gdouble vertices_mm[GST_POSCOM_VERTEX_COUNT][3];
  /** The thesis's in-plane angle (5.3), degrees. */
  gdouble angle_deg;
  /** RMS distance of the triangulated vertices from the fitted model. */
  gdouble rms_mm;
  /** RMS reprojection error of the fitted model in both views. */
  gdouble reprojection_px;
  /** How the half-turn symmetry was resolved (interned string). */
  const gchar *symmetry;
  /** The rotation as a unit quaternion w, x, y, z (w >= 0). */
  gdouble quaternion_wxyz[4];
  /** Covariance from the fit's residuals, row-major 6x6 in the order x, y,
   * z (mm, the centre), rx, ry, rz (rad, a rotation vector in the reference
   * frame): ROS PoseWithCovariance's order (docs/json-lines.md). */
  gboolean has_covariance;
  gdouble covariance[36];
} GstPoscomPose;

/** Why a target of the frame got no pose, with how many times (interned). */
typedef struct {
  const gchar *reason;
  guint count;
} GstPoscomReason;

typedef struct {
  GstMeta meta;
  guint64 frame;
  /** "left-camera", "world", "target:<id>", ... (interned string). */
  const gchar *reference;
  guint n_poses;
  GstPoscomPose *poses;
  /** T_world_left when the rig was placed in the cell frame. */
  gboolean has_rig_pose;
  gdouble rig_position_mm[3];
  gdouble rig_rotation[9];
  /** Counted reasons for targets without a pose (only non-zero counts). */
  guint n_reasons;
  GstPoscomReason *reasons;
} GstPoscomPoseMeta;

GST_POSCOM_API GType gst_poscom_pose_meta_api_get_type(void);
#define GST_POSCOM_POSE_META_API_TYPE (gst_poscom_pose_meta_api_get_type())

GST_POSCOM_API const GstMetaInfo *gst_poscom_pose_meta_get_info(void);
#define GST_POSCOM_POSE_META_INFO (gst_poscom_pose_meta_get_info())

/** Attach a pose meta with no poses; fill it with the setters below. */
GST_POSCOM_API GstPoscomPoseMeta *
gst_buffer_add_poscom_pose_meta(GstBuffer *buffer, guint64 frame,
                                const gchar *reference);
GST_POSCOM_API GstPoscomPoseMeta *
gst_buffer_get_poscom_pose_meta(GstBuffer *buffer);

/** Replace the poses (copied). */
GST_POSCOM_API void gst_poscom_pose_meta_set_poses(GstPoscomPoseMeta *meta,
                                                   const GstPoscomPose *poses,
                                                   guint n_poses);
/** Add `count` to a reason (counts of one reason accumulate). */
GST_POSCOM_API void gst_poscom_pose_meta_add_reason(GstPoscomPoseMeta *meta,
                                                    const gchar *reason,
                                                    guint count);
/** Set T_world_left. */
GST_POSCOM_API void
gst_poscom_pose_meta_set_rig_pose(GstPoscomPoseMeta *meta,
                                  const gdouble position_mm[3],
                                  const gdouble rotation[9]);
/** Count of a reason, 0 when absent. */
GST_POSCOM_API guint gst_poscom_pose_meta_get_reason(
    const GstPoscomPoseMeta *meta, const gchar *reason);

/** One JSON line (no newline) of the poses contract, with "reasons" added
 * when any target went without a pose. Free with g_free(). */
GST_POSCOM_API gchar *
gst_poscom_pose_meta_to_json(const GstPoscomPoseMeta *meta, GstClockTime pts);
/** The same with "capture_utc": @capture_utc_ns is the wall-clock capture
 * time in ns since 1970-01-01 UTC, or -1 (written as null). */
GST_POSCOM_API gchar *
gst_poscom_pose_meta_to_json_at(const GstPoscomPoseMeta *meta, GstClockTime pts,
                                gint64 capture_utc_ns);

/** "poscom-pose": frame, reference, targets (array of "poscom-target-pose":
 * id, position-mm[3], rotation[9], vertices-mm[24], angle-deg, rms-mm,
 * reprojection-px, symmetry), rig-position-mm / rig-rotation when known,
 * reasons (a "poscom-reasons" structure of reason=count). */
GST_POSCOM_API GstStructure *
gst_poscom_pose_meta_to_structure(const GstPoscomPoseMeta *meta);

G_END_DECLS
