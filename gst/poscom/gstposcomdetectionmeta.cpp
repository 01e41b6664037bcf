#include "gstposcomdetectionmeta.h"

#include "poscom-bridge.h"
#include "poscom-value.h"
#include "poscom/core/json_lines.h"

#include <cstring>
#include <gst/video/video.h>

using namespace poscom::gstbridge;

extern "C" {

const gchar *gst_poscom_view_to_string(GstPoscomView view) {
  return view == GST_POSCOM_VIEW_RIGHT ? "right" : "left";
}

static GstPoscomTarget *copy_targets(const GstPoscomTarget *targets, guint n) {
  return n ? static_cast<GstPoscomTarget *>(
                 g_memdup2(targets, sizeof(GstPoscomTarget) * n))
           : nullptr;
}

void gst_poscom_view_detections_copy_into(GstPoscomViewDetections *dst,
                                          const GstPoscomViewDetections *src) {
  *dst = *src;
  dst->targets = copy_targets(src->targets, src->n_targets);
  dst->unidentified = copy_targets(src->unidentified, src->n_unidentified);
  dst->saturated = copy_targets(src->saturated, src->n_saturated);
}

void gst_poscom_view_detections_clear(GstPoscomViewDetections *dets) {
  g_free(dets->targets);
  g_free(dets->unidentified);
  g_free(dets->saturated);
  memset(dets, 0, sizeof(*dets));
}

void gst_poscom_view_detections_scale(GstPoscomViewDetections *dets,
                                      gint new_width, gint new_height) {
  if (dets->width <= 0 || dets->height <= 0)
    return;
  // Pixel centres, not pixel corners, are the coordinates (CONVENTIONS.md).
  const double sx = double(new_width) / dets->width;
  const double sy = double(new_height) / dets->height;
  auto map = [sx, sy](gdouble p[2]) {
    p[0] = (p[0] + 0.5) * sx - 0.5;
    p[1] = (p[1] + 0.5) * sy - 0.5;
  };
  auto map_all = [&map](GstPoscomTarget *targets, guint n) {
    for (guint k = 0; k < n; ++k) {
      for (auto &v : targets[k].vertices_px)
        map(v);
      map(targets[k].center_px);
    }
  };
  map_all(dets->targets, dets->n_targets);
  map_all(dets->unidentified, dets->n_unidentified);
  map_all(dets->saturated, dets->n_saturated);
  dets->width = new_width;
  dets->height = new_height;
}

// Accessors for bindings (GI), which cannot index the structs' C arrays.
const gdouble *gst_poscom_target_get_vertices_px(const GstPoscomTarget *t) {
  g_return_val_if_fail(t != nullptr, nullptr);
  return &t->vertices_px[0][0];
}

const gdouble *gst_poscom_target_get_center_px(const GstPoscomTarget *t) {
  g_return_val_if_fail(t != nullptr, nullptr);
  return t->center_px;
}

const GstPoscomTarget *
gst_poscom_view_detections_get_target(const GstPoscomViewDetections *dets,
                                      guint index) {
  g_return_val_if_fail(dets != nullptr, nullptr);
  return index < dets->n_targets ? &dets->targets[index] : nullptr;
}

const GstPoscomTarget *
gst_poscom_view_detections_get_unidentified(const GstPoscomViewDetections *dets,
                                            guint index) {
  g_return_val_if_fail(dets != nullptr, nullptr);
  return index < dets->n_unidentified ? &dets->unidentified[index] : nullptr;
}

const GstPoscomTarget *
gst_poscom_view_detections_get_saturated(const GstPoscomViewDetections *dets,
                                         guint index) {
  g_return_val_if_fail(dets != nullptr, nullptr);
  return index < dets->n_saturated ? &dets->saturated[index] : nullptr;
}

static gboolean detection_meta_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstPoscomDetectionMeta *>(meta);
  m->frame = 0;
  memset(&m->detections, 0, sizeof(m->detections));
  return TRUE;
}

static void detection_meta_free(GstMeta *meta, GstBuffer *) {
  auto *m = reinterpret_cast<GstPoscomDetectionMeta *>(meta);
  gst_poscom_view_detections_clear(&m->detections);
}

static gboolean detection_meta_transform(GstBuffer *dest, GstMeta *meta,
                                         GstBuffer *, GQuark type,
                                         gpointer data) {
  auto *src = reinterpret_cast<GstPoscomDetectionMeta *>(meta);
  const bool is_copy = GST_META_TRANSFORM_IS_COPY(type);
  const bool is_scale = GST_VIDEO_META_TRANSFORM_IS_SCALE(type);
  if (!is_copy && !is_scale)
    return FALSE; // unknown transform: the coordinates would be wrong
  if (is_copy) {
    auto *copy = static_cast<GstMetaTransformCopy *>(data);
    if (copy->region)
      return FALSE; // a sub-buffer of bytes is not an image any more
  }
  auto *dst = reinterpret_cast<GstPoscomDetectionMeta *>(
      gst_buffer_add_meta(dest, GST_POSCOM_DETECTION_META_INFO, nullptr));
  if (!dst)
    return FALSE;
  dst->frame = src->frame;
  gst_poscom_view_detections_copy_into(&dst->detections, &src->detections);
  if (is_scale) {
    auto *t = static_cast<GstVideoMetaTransform *>(data);
    gst_poscom_view_detections_scale(&dst->detections,
                                     GST_VIDEO_INFO_WIDTH(t->out_info),
                                     GST_VIDEO_INFO_HEIGHT(t->out_info));
  }
  return TRUE;
}

GType gst_poscom_detection_meta_api_get_type(void) {
  static GType type = 0;
  static const gchar *tags[] = {GST_META_TAG_VIDEO_STR,
                                GST_META_TAG_VIDEO_SIZE_STR,
                                GST_META_TAG_VIDEO_ORIENTATION_STR, nullptr};
  if (g_once_init_enter(&type)) {
    GType t = gst_meta_api_type_register("GstPoscomDetectionMetaAPI", tags);
    g_once_init_leave(&type, t);
  }
  return type;
}

const GstMetaInfo *gst_poscom_detection_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi = gst_meta_register(
        GST_POSCOM_DETECTION_META_API_TYPE, "GstPoscomDetectionMeta",
        sizeof(GstPoscomDetectionMeta), detection_meta_init,
        detection_meta_free, detection_meta_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstPoscomDetectionMeta *gst_buffer_add_poscom_detection_meta(
    GstBuffer *buffer, GstPoscomView view, gint width, gint height,
    const GstPoscomTarget *targets, guint n_targets, guint64 frame) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  g_return_val_if_fail(n_targets == 0 || targets != nullptr, nullptr);
  auto *m = reinterpret_cast<GstPoscomDetectionMeta *>(
      gst_buffer_add_meta(buffer, GST_POSCOM_DETECTION_META_INFO, nullptr));
  if (!m)
    return nullptr;
  GstPoscomViewDetections src{};
  src.view = view;
  src.width = width;
  src.height = height;
  src.n_targets = n_targets;
  src.targets = const_cast<GstPoscomTarget *>(targets);
  gst_poscom_view_detections_copy_into(&m->detections, &src);
  m->frame = frame;
  return m;
}

GstPoscomDetectionMeta *gst_buffer_add_poscom_view_detections_meta(
    GstBuffer *buffer, const GstPoscomViewDetections *dets, guint64 frame) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  g_return_val_if_fail(dets != nullptr, nullptr);
  g_return_val_if_fail(dets->n_targets == 0 || dets->targets, nullptr);
  g_return_val_if_fail(dets->n_unidentified == 0 || dets->unidentified,
                       nullptr);
  g_return_val_if_fail(dets->n_saturated == 0 || dets->saturated, nullptr);
  auto *m = reinterpret_cast<GstPoscomDetectionMeta *>(
      gst_buffer_add_meta(buffer, GST_POSCOM_DETECTION_META_INFO, nullptr));
  if (!m)
    return nullptr;
  gst_poscom_view_detections_copy_into(&m->detections, dets);
  m->frame = frame;
  return m;
}

GstPoscomDetectionMeta *
gst_buffer_get_poscom_detection_meta(GstBuffer *buffer) {
  return reinterpret_cast<GstPoscomDetectionMeta *>(
      gst_buffer_get_meta(buffer, GST_POSCOM_DETECTION_META_API_TYPE));
}

const GstPoscomViewDetections *
gst_poscom_detection_meta_get_detections(const GstPoscomDetectionMeta *meta) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  return &meta->detections;
}

gchar *gst_poscom_view_detections_to_json(const GstPoscomViewDetections *dets,
                                          guint64 frame, GstClockTime pts) {
  return gst_poscom_view_detections_to_json_at(dets, frame, pts, -1);
}

gchar *
gst_poscom_view_detections_to_json_at(const GstPoscomViewDetections *dets,
                                      guint64 frame, GstClockTime pts,
                                      gint64 capture_utc_ns) {
  g_return_val_if_fail(dets != nullptr, nullptr);
  poscom::LineStamp stamp;
  stamp.frame = int64_t(frame);
  stamp.pts_ns = GST_CLOCK_TIME_IS_VALID(pts) ? int64_t(pts) : -1;
  stamp.capture_utc_ns = capture_utc_ns;
  std::string line = poscom::detections_json_line(
      stamp, gst_poscom_view_to_string(dets->view), from_c(*dets));
  return g_strdup(line.c_str());
}

gchar *gst_poscom_detection_meta_to_json(const GstPoscomDetectionMeta *meta,
                                         GstClockTime pts) {
  return gst_poscom_detection_meta_to_json_at(meta, pts, -1);
}

gchar *gst_poscom_detection_meta_to_json_at(const GstPoscomDetectionMeta *meta,
                                            GstClockTime pts,
                                            gint64 capture_utc_ns) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  return gst_poscom_view_detections_to_json_at(&meta->detections, meta->frame,
                                               pts, capture_utc_ns);
}

GstStructure *gst_poscom_target_to_structure(const GstPoscomTarget *t) {
  g_return_val_if_fail(t != nullptr, nullptr);
  GstStructure *s = gst_structure_new(
      "poscom-target", "id", G_TYPE_INT, t->id, "ratio", G_TYPE_DOUBLE,
      t->ratio, "center-x", G_TYPE_DOUBLE, t->center_px[0], "center-y",
      G_TYPE_DOUBLE, t->center_px[1], "score", G_TYPE_DOUBLE, t->score,
      nullptr);
  set_double_array(s, "vertices", &t->vertices_px[0][0],
                   2 * GST_POSCOM_VERTEX_COUNT);
  return s;
}

GstStructure *
gst_poscom_view_detections_to_structure(const GstPoscomViewDetections *dets,
                                        guint64 frame) {
  g_return_val_if_fail(dets != nullptr, nullptr);
  GstStructure *s =
      gst_structure_new("poscom-detections", "view", G_TYPE_STRING,
                        gst_poscom_view_to_string(dets->view), "width",
                        G_TYPE_INT, dets->width, "height", G_TYPE_INT,
                        dets->height, "frame", G_TYPE_UINT64, frame, nullptr);
  const auto set_targets = [s](const char *field,
                               const GstPoscomTarget *targets, guint n) {
    GValue arr = G_VALUE_INIT;
    gst_value_array_init(&arr, n);
    for (guint k = 0; k < n; ++k)
      append_structure(&arr, gst_poscom_target_to_structure(&targets[k]));
    gst_structure_take_value(s, field, &arr);
  };
  set_targets("targets", dets->targets, dets->n_targets);
  set_targets("unidentified-targets", dets->unidentified, dets->n_unidentified);
  set_targets("saturated-targets", dets->saturated, dets->n_saturated);
  return s;
}

GstStructure *
gst_poscom_detection_meta_to_structure(const GstPoscomDetectionMeta *meta) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  return gst_poscom_view_detections_to_structure(&meta->detections,
                                                 meta->frame);
}

} // extern "C"
