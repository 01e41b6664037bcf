#include "gstposcomposemeta.h"

#include "poscom-bridge.h"
#include "poscom-value.h"
#include "poscom/core/json_lines.h"

#include <cstring>
#include <nlohmann/json.hpp>

using namespace poscom::gstbridge;

extern "C" {

// Accessors for bindings (GI), which cannot index the structs' C arrays.
const gdouble *gst_poscom_pose_get_position_mm(const GstPoscomPose *pose) {
  g_return_val_if_fail(pose != nullptr, nullptr);
  return pose->position_mm;
}

const gdouble *gst_poscom_pose_get_rotation(const GstPoscomPose *pose) {
  g_return_val_if_fail(pose != nullptr, nullptr);
  return pose->rotation;
}

const gdouble *gst_poscom_pose_get_quaternion_wxyz(const GstPoscomPose *pose) {
  g_return_val_if_fail(pose != nullptr, nullptr);
  return pose->quaternion_wxyz;
}

const gdouble *gst_poscom_pose_get_vertices_mm(const GstPoscomPose *pose) {
  g_return_val_if_fail(pose != nullptr, nullptr);
  return &pose->vertices_mm[0][0];
}

const gdouble *gst_poscom_pose_get_covariance(const GstPoscomPose *pose) {
  g_return_val_if_fail(pose != nullptr, nullptr);
  return pose->has_covariance ? pose->covariance : nullptr;
}

static gboolean pose_meta_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstPoscomPoseMeta *>(meta);
  const size_t offset = sizeof(GstMeta);
  memset(reinterpret_cast<char *>(m) + offset, 0,
         sizeof(GstPoscomPoseMeta) - offset);
  m->reference = g_intern_static_string("left-camera");
  return TRUE;
}

static void pose_meta_free(GstMeta *meta, GstBuffer *) {
  auto *m = reinterpret_cast<GstPoscomPoseMeta *>(meta);
  g_free(m->poses);
  g_free(m->reasons);
  m->poses = nullptr;
  m->reasons = nullptr;
  m->n_poses = m->n_reasons = 0;
}

// Poses are in millimetres: no image transform changes them, so every
// transform copies.
static gboolean pose_meta_transform(GstBuffer *dest, GstMeta *meta, GstBuffer *,
                                    GQuark, gpointer) {
  auto *src = reinterpret_cast<GstPoscomPoseMeta *>(meta);
  GstPoscomPoseMeta *dst =
      gst_buffer_add_poscom_pose_meta(dest, src->frame, src->reference);
  if (!dst)
    return FALSE;
  gst_poscom_pose_meta_set_poses(dst, src->poses, src->n_poses);
  for (guint k = 0; k < src->n_reasons; ++k)
    gst_poscom_pose_meta_add_reason(dst, src->reasons[k].reason,
                                    src->reasons[k].count);
  if (src->has_rig_pose)
    gst_poscom_pose_meta_set_rig_pose(dst, src->rig_position_mm,
                                      src->rig_rotation);
  dst->rig = src->rig;
  return TRUE;
}

GType gst_poscom_pose_meta_api_get_type(void) {
  static GType type = 0;
  static const gchar *tags[] = {nullptr};
  if (g_once_init_enter(&type)) {
    GType t = gst_meta_api_type_register("GstPoscomPoseMetaAPI", tags);
    g_once_init_leave(&type, t);
  }
  return type;
}

const GstMetaInfo *gst_poscom_pose_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi =
        gst_meta_register(GST_POSCOM_POSE_META_API_TYPE, "GstPoscomPoseMeta",
                          sizeof(GstPoscomPoseMeta), pose_meta_init,
                          pose_meta_free, pose_meta_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstPoscomPoseMeta *gst_buffer_add_poscom_pose_meta(GstBuffer *buffer,
                                                   guint64 frame,
                                                   const gchar *reference) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  auto *m = reinterpret_cast<GstPoscomPoseMeta *>(
      gst_buffer_add_meta(buffer, GST_POSCOM_POSE_META_INFO, nullptr));
  if (!m)
    return nullptr;
  m->frame = frame;
  if (reference)
    m->reference = g_intern_string(reference);
  return m;
}

GstPoscomPoseMeta *gst_buffer_get_poscom_pose_meta(GstBuffer *buffer) {
  return reinterpret_cast<GstPoscomPoseMeta *>(
      gst_buffer_get_meta(buffer, GST_POSCOM_POSE_META_API_TYPE));
}

void gst_poscom_pose_meta_set_rig(GstPoscomPoseMeta *meta, const gchar *rig) {
  g_return_if_fail(meta != nullptr);
  meta->rig = rig ? g_intern_string(rig) : nullptr;
}

void gst_poscom_pose_meta_set_poses(GstPoscomPoseMeta *meta,
                                    const GstPoscomPose *poses, guint n_poses) {
  g_return_if_fail(meta != nullptr);
  g_return_if_fail(n_poses == 0 || poses != nullptr);
  g_free(meta->poses);
  meta->poses = n_poses ? static_cast<GstPoscomPose *>(
                              g_memdup2(poses, sizeof(GstPoscomPose) * n_poses))
                        : nullptr;
  meta->n_poses = n_poses;
  for (guint k = 0; k < n_poses; ++k)
    if (meta->poses[k].symmetry)
      meta->poses[k].symmetry = g_intern_string(meta->poses[k].symmetry);
}

void gst_poscom_pose_meta_add_reason(GstPoscomPoseMeta *meta,
                                     const gchar *reason, guint count) {
  g_return_if_fail(meta != nullptr && reason != nullptr);
  if (count == 0)
    return;
  const gchar *interned = g_intern_string(reason);
  for (guint k = 0; k < meta->n_reasons; ++k) {
    if (meta->reasons[k].reason == interned) {
      meta->reasons[k].count += count;
      return;
    }
  }
  meta->reasons = static_cast<GstPoscomReason *>(
      g_realloc_n(meta->reasons, meta->n_reasons + 1, sizeof(GstPoscomReason)));
  meta->reasons[meta->n_reasons++] = {interned, count};
}

guint gst_poscom_pose_meta_get_reason(const GstPoscomPoseMeta *meta,
                                      const gchar *reason) {
  g_return_val_if_fail(meta != nullptr && reason != nullptr, 0);
  for (guint k = 0; k < meta->n_reasons; ++k)
    if (g_strcmp0(meta->reasons[k].reason, reason) == 0)
      return meta->reasons[k].count;
  return 0;
}

void gst_poscom_pose_meta_set_rig_pose(GstPoscomPoseMeta *meta,
                                       const gdouble position_mm[3],
                                       const gdouble rotation[9]) {
  g_return_if_fail(meta != nullptr && position_mm && rotation);
  memcpy(meta->rig_position_mm, position_mm, sizeof(meta->rig_position_mm));
  memcpy(meta->rig_rotation, rotation, sizeof(meta->rig_rotation));
  meta->has_rig_pose = TRUE;
}

const GstPoscomPose *
gst_poscom_pose_meta_get_pose(const GstPoscomPoseMeta *meta, guint index) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  return index < meta->n_poses ? &meta->poses[index] : nullptr;
}

const gchar *gst_poscom_pose_meta_get_reason_at(const GstPoscomPoseMeta *meta,
                                                guint index, guint *count) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  const bool in_range = index < meta->n_reasons;
  if (count)
    *count = in_range ? meta->reasons[index].count : 0;
  return in_range ? meta->reasons[index].reason : nullptr;
}

const gdouble *
gst_poscom_pose_meta_get_rig_position_mm(const GstPoscomPoseMeta *meta) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  return meta->has_rig_pose ? meta->rig_position_mm : nullptr;
}

const gdouble *
gst_poscom_pose_meta_get_rig_rotation(const GstPoscomPoseMeta *meta) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  return meta->has_rig_pose ? meta->rig_rotation : nullptr;
}

gchar *gst_poscom_pose_meta_to_json(const GstPoscomPoseMeta *meta,
                                    GstClockTime pts) {
  return gst_poscom_pose_meta_to_json_at(meta, pts, -1);
}

gchar *gst_poscom_pose_meta_to_json_at(const GstPoscomPoseMeta *meta,
                                       GstClockTime pts,
                                       gint64 capture_utc_ns) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  poscom::LineStamp stamp;
  stamp.frame = int64_t(meta->frame);
  stamp.pts_ns = GST_CLOCK_TIME_IS_VALID(pts) ? int64_t(pts) : -1;
  stamp.capture_utc_ns = capture_utc_ns;
  std::string line = poscom::poses_json_line(stamp, from_c(*meta));
  if (meta->n_reasons > 0) {
    // An addition to the contract: why targets of this frame got no pose.
    // Ordered, so that the header stays first.
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(line);
    for (guint k = 0; k < meta->n_reasons; ++k)
      j["reasons"][meta->reasons[k].reason] = meta->reasons[k].count;
    line = j.dump();
  }
  return g_strdup(line.c_str());
}

static GstStructure *pose_to_structure(const GstPoscomPose *p) {
  GstStructure *s = gst_structure_new(
      "poscom-target-pose", "id", G_TYPE_INT, p->id, "angle-deg", G_TYPE_DOUBLE,
      p->angle_deg, "rms-mm", G_TYPE_DOUBLE, p->rms_mm, "reprojection-px",
      G_TYPE_DOUBLE, p->reprojection_px, "symmetry", G_TYPE_STRING,
      p->symmetry ? p->symmetry : "", nullptr);
  set_double_array(s, "position-mm", p->position_mm, 3);
  set_double_array(s, "rotation", p->rotation, 9);
  set_double_array(s, "vertices-mm", &p->vertices_mm[0][0],
                   3 * GST_POSCOM_VERTEX_COUNT);
  set_double_array(s, "quaternion-wxyz", p->quaternion_wxyz, 4);
  if (p->has_covariance)
    set_double_array(s, "covariance", p->covariance, 36);
  return s;
}

GstStructure *gst_poscom_pose_meta_to_structure(const GstPoscomPoseMeta *m) {
  g_return_val_if_fail(m != nullptr, nullptr);
  GstStructure *s =
      gst_structure_new("poscom-pose", "frame", G_TYPE_UINT64, m->frame,
                        "reference", G_TYPE_STRING, m->reference, nullptr);
  GValue arr = G_VALUE_INIT;
  gst_value_array_init(&arr, m->n_poses);
  for (guint k = 0; k < m->n_poses; ++k)
    append_structure(&arr, pose_to_structure(&m->poses[k]));
  gst_structure_take_value(s, "targets", &arr);
  if (m->rig)
    gst_structure_set(s, "rig", G_TYPE_STRING, m->rig, nullptr);
  if (m->has_rig_pose) {
    set_double_array(s, "rig-position-mm", m->rig_position_mm, 3);
    set_double_array(s, "rig-rotation", m->rig_rotation, 9);
  }
  GstStructure *reasons = gst_structure_new_empty("poscom-reasons");
  for (guint k = 0; k < m->n_reasons; ++k)
    gst_structure_set(reasons, m->reasons[k].reason, G_TYPE_UINT,
                      m->reasons[k].count, nullptr);
  gst_structure_set(s, "reasons", GST_TYPE_STRUCTURE, reasons, nullptr);
  gst_structure_free(reasons);
  return s;
}

} // extern "C"
