/* 6-DoF poses of one stereo frame as buffer metadata (docs/json-lines.md,
 * "Poses"). Millimetres; rotation is target frame -> reference, row-major. */
#pragma once

#include <gst/gst.h>
#include <gst/poscom/gstposcomdetectionmeta.h>
#include <gst/poscom/poscom-prelude.h>

G_BEGIN_DECLS

/**
 * GstPoscomPose:
 * @id: catalog id of the target
 * @position_mm: target centre P0 in the reference frame (mm)
 * @rotation: target frame -> reference, row-major
 * @vertices_mm: the 8 triangulated vertices in the reference frame (mm)
 * @angle_deg: the thesis's in-plane angle (5.3), degrees
 * @rms_mm: RMS distance of the triangulated vertices from the fitted model
 * @reprojection_px: RMS reprojection error of the fitted model in both views
 * @symmetry: how the half-turn symmetry was resolved (interned string)
 * @quaternion_wxyz: the rotation as a unit quaternion w, x, y, z (w >= 0)
 * @has_covariance: whether @covariance is set
 * @covariance: covariance from the fit's residuals, row-major 6x6 in the
 *     order x, y, z (mm, the centre), rx, ry, rz (rad, a rotation vector in
 *     the reference frame): ROS PoseWithCovariance's order
 *     (docs/json-lines.md).
 *
 * The pose of one target.
 */
typedef struct {
  gint id;
  gdouble position_mm[3];
  gdouble rotation[9];
  gdouble vertices_mm[GST_POSCOM_VERTEX_COUNT][3];
  gdouble angle_deg;
  gdouble rms_mm;
  gdouble reprojection_px;
  const gchar *symmetry;
  gdouble quaternion_wxyz[4];
  gboolean has_covariance;
  gdouble covariance[36];
} GstPoscomPose;

/**
 * gst_poscom_pose_get_position_mm:
 * @pose: a pose
 *
 * Returns: (transfer none) (array fixed-size=3): the centre x, y, z (mm).
 */
GST_POSCOM_API const gdouble *
gst_poscom_pose_get_position_mm(const GstPoscomPose *pose);
/**
 * gst_poscom_pose_get_rotation:
 * @pose: a pose
 *
 * Returns: (transfer none) (array fixed-size=9): the rotation, row-major.
 */
GST_POSCOM_API const gdouble *
gst_poscom_pose_get_rotation(const GstPoscomPose *pose);
/**
 * gst_poscom_pose_get_quaternion_wxyz:
 * @pose: a pose
 *
 * Returns: (transfer none) (array fixed-size=4): the rotation as w, x, y, z.
 */
GST_POSCOM_API const gdouble *
gst_poscom_pose_get_quaternion_wxyz(const GstPoscomPose *pose);
/**
 * gst_poscom_pose_get_vertices_mm:
 * @pose: a pose
 *
 * Returns: (transfer none) (array fixed-size=24): the vertices as x0, y0,
 *     z0, x1, ... (mm).
 */
GST_POSCOM_API const gdouble *
gst_poscom_pose_get_vertices_mm(const GstPoscomPose *pose);
/**
 * gst_poscom_pose_get_covariance:
 * @pose: a pose
 *
 * Returns: (transfer none) (nullable) (array fixed-size=36): the covariance,
 *     row-major 6x6, or %NULL when the pose has none.
 */
GST_POSCOM_API const gdouble *
gst_poscom_pose_get_covariance(const GstPoscomPose *pose);

/**
 * GstPoscomReason:
 * @reason: the reason (interned)
 * @count: how many targets
 *
 * Why a target of the frame got no pose, with how many times.
 */
typedef struct {
  const gchar *reason;
  guint count;
} GstPoscomReason;

/**
 * GstPoscomPoseMeta:
 * @meta: the parent #GstMeta
 * @frame: frame counter
 * @reference: "left-camera", "world", "target:<id>", ... (interned string)
 * @n_poses: length of @poses
 * @poses: (array length=n_poses): the poses
 * @has_rig_pose: whether @rig_position_mm and @rig_rotation are set
 * @rig_position_mm: T_world_left's translation (mm), when the rig was placed
 *     in the cell frame
 * @rig_rotation: T_world_left's rotation, row-major
 * @n_reasons: length of @reasons
 * @reasons: (array length=n_reasons): counted reasons for targets without a
 *     pose (only non-zero counts)
 * @rig: (nullable): the rig's name (poscomlocate rig=; interned string),
 *     %NULL when not named
 *
 * The poses of one stereo frame.
 */
typedef struct {
  GstMeta meta;
  guint64 frame;
  const gchar *reference;
  guint n_poses;
  GstPoscomPose *poses;
  gboolean has_rig_pose;
  gdouble rig_position_mm[3];
  gdouble rig_rotation[9];
  guint n_reasons;
  GstPoscomReason *reasons;
  const gchar *rig;
} GstPoscomPoseMeta;

GST_POSCOM_API GType gst_poscom_pose_meta_api_get_type(void);
#define GST_POSCOM_POSE_META_API_TYPE (gst_poscom_pose_meta_api_get_type())

/**
 * gst_poscom_pose_meta_get_info:
 *
 * Returns: (transfer none): the registration of the meta.
 */
GST_POSCOM_API const GstMetaInfo *gst_poscom_pose_meta_get_info(void);
#define GST_POSCOM_POSE_META_INFO (gst_poscom_pose_meta_get_info())

/**
 * gst_buffer_add_poscom_pose_meta:
 * @buffer: a writable buffer
 * @frame: frame counter
 * @reference: (nullable): the reference frame, %NULL: "left-camera"
 *
 * Attach a pose meta with no poses; fill it with the setters below.
 *
 * Returns: (transfer none) (nullable): the meta, %NULL on failure.
 */
GST_POSCOM_API GstPoscomPoseMeta *
gst_buffer_add_poscom_pose_meta(GstBuffer *buffer, guint64 frame,
                                const gchar *reference);
/**
 * gst_buffer_get_poscom_pose_meta:
 * @buffer: a buffer
 *
 * Returns: (transfer none) (nullable): the pose meta of the buffer, or
 *     %NULL.
 */
GST_POSCOM_API GstPoscomPoseMeta *
gst_buffer_get_poscom_pose_meta(GstBuffer *buffer);

/**
 * gst_poscom_pose_meta_set_poses:
 * @meta: a pose meta
 * @poses: (array length=n_poses) (nullable): the poses (copied)
 * @n_poses: length of @poses
 *
 * Replace the poses.
 */
GST_POSCOM_API void gst_poscom_pose_meta_set_poses(GstPoscomPoseMeta *meta,
                                                   const GstPoscomPose *poses,
                                                   guint n_poses);
/**
 * gst_poscom_pose_meta_add_reason:
 * @meta: a pose meta
 * @reason: the reason
 * @count: how many targets
 *
 * Add @count to a reason (counts of one reason accumulate).
 */
GST_POSCOM_API void gst_poscom_pose_meta_add_reason(GstPoscomPoseMeta *meta,
                                                    const gchar *reason,
                                                    guint count);
/**
 * gst_poscom_pose_meta_set_rig_pose:
 * @meta: a pose meta
 * @position_mm: (array fixed-size=3): translation (mm)
 * @rotation: (array fixed-size=9): rotation, row-major
 *
 * Set T_world_left.
 */
GST_POSCOM_API void
gst_poscom_pose_meta_set_rig_pose(GstPoscomPoseMeta *meta,
                                  const gdouble position_mm[3],
                                  const gdouble rotation[9]);
/**
 * gst_poscom_pose_meta_set_rig:
 * @meta: a pose meta
 * @rig: (nullable): the rig's name, %NULL: not named
 *
 * Name the rig the poses come from.
 */
GST_POSCOM_API void gst_poscom_pose_meta_set_rig(GstPoscomPoseMeta *meta,
                                                 const gchar *rig);
/**
 * gst_poscom_pose_meta_get_reason:
 * @meta: a pose meta
 * @reason: the reason
 *
 * Returns: the count of @reason, 0 when absent.
 */
GST_POSCOM_API guint gst_poscom_pose_meta_get_reason(
    const GstPoscomPoseMeta *meta, const gchar *reason);

/**
 * gst_poscom_pose_meta_get_pose:
 * @meta: a pose meta
 * @index: 0 .. n_poses - 1
 *
 * Returns: (transfer none) (nullable): pose @index, %NULL when out of range.
 */
GST_POSCOM_API const GstPoscomPose *
gst_poscom_pose_meta_get_pose(const GstPoscomPoseMeta *meta, guint index);
/**
 * gst_poscom_pose_meta_get_reason_at:
 * @meta: a pose meta
 * @index: 0 .. n_reasons - 1
 * @count: (out) (optional): its count
 *
 * Returns: (transfer none) (nullable): reason @index, %NULL when out of
 *     range.
 */
GST_POSCOM_API const gchar *
gst_poscom_pose_meta_get_reason_at(const GstPoscomPoseMeta *meta, guint index,
                                   guint *count);
/**
 * gst_poscom_pose_meta_get_rig_position_mm:
 * @meta: a pose meta
 *
 * Returns: (transfer none) (nullable) (array fixed-size=3): T_world_left's
 *     translation (mm), %NULL when the rig is not placed.
 */
GST_POSCOM_API const gdouble *
gst_poscom_pose_meta_get_rig_position_mm(const GstPoscomPoseMeta *meta);
/**
 * gst_poscom_pose_meta_get_rig_rotation:
 * @meta: a pose meta
 *
 * Returns: (transfer none) (nullable) (array fixed-size=9): T_world_left's
 *     rotation (row-major), %NULL when the rig is not placed.
 */
GST_POSCOM_API const gdouble *
gst_poscom_pose_meta_get_rig_rotation(const GstPoscomPoseMeta *meta);

/**
 * gst_poscom_pose_meta_to_json:
 * @meta: a pose meta
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE
 *
 * Returns: (transfer full): one JSON line (no newline) of the poses
 *     contract, with "reasons" added when any target went without a pose.
 *     Free with g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_pose_meta_to_json(const GstPoscomPoseMeta *meta, GstClockTime pts);
/**
 * gst_poscom_pose_meta_to_json_at:
 * @meta: a pose meta
 * @pts: presentation time, may be %GST_CLOCK_TIME_NONE
 * @capture_utc_ns: wall-clock capture time in ns since 1970-01-01 UTC, or -1
 *     (written as null)
 *
 * Returns: (transfer full): the same with "capture_utc". Free with g_free().
 */
GST_POSCOM_API gchar *
gst_poscom_pose_meta_to_json_at(const GstPoscomPoseMeta *meta, GstClockTime pts,
                                gint64 capture_utc_ns);

/**
 * gst_poscom_pose_meta_to_structure:
 * @meta: a pose meta
 *
 * Returns: (transfer full): "poscom-pose": frame, reference, targets (array
 *     of "poscom-target-pose": id, position-mm[3], rotation[9],
 *     vertices-mm[24], angle-deg, rms-mm, reprojection-px, symmetry),
 *     rig-position-mm / rig-rotation when known, reasons (a "poscom-reasons"
 *     structure of reason=count).
 */
GST_POSCOM_API GstStructure *
gst_poscom_pose_meta_to_structure(const GstPoscomPoseMeta *meta);

G_END_DECLS
