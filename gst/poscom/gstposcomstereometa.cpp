#include "gstposcomstereometa.h"

#include "poscom-value.h"

#include <cmath>
#include <cstring>
#include <gst/video/video.h>
#include <initializer_list>

using namespace poscom::gstbridge;

extern "C" {

static gboolean stereo_meta_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstPoscomStereoMeta *>(meta);
  const size_t offset = sizeof(GstMeta);
  memset(reinterpret_cast<char *>(m) + offset, 0,
         sizeof(GstPoscomStereoMeta) - offset);
  m->pts[0] = m->pts[1] = GST_CLOCK_TIME_NONE;
  m->views[1].view = GST_POSCOM_VIEW_RIGHT;
  return TRUE;
}

static void stereo_meta_free(GstMeta *meta, GstBuffer *) {
  auto *m = reinterpret_cast<GstPoscomStereoMeta *>(meta);
  gst_poscom_view_detections_clear(&m->views[0]);
  gst_poscom_view_detections_clear(&m->views[1]);
  g_free(m->pairs);
  m->pairs = nullptr;
  m->n_pairs = 0;
}

// Only the views that are in the picture change with it: both when side by
// side, the left one otherwise.
static void stereo_meta_scale(GstPoscomStereoMeta *m,
                              const GstVideoMetaTransform *t) {
  const int in_w = GST_VIDEO_INFO_WIDTH(t->in_info);
  const int in_h = GST_VIDEO_INFO_HEIGHT(t->in_info);
  const int out_w = GST_VIDEO_INFO_WIDTH(t->out_info);
  const int out_h = GST_VIDEO_INFO_HEIGHT(t->out_info);
  if (in_w <= 0 || in_h <= 0)
    return;
  const int n_views = m->side_by_side ? 2 : 1;
  for (int v = 0; v < n_views; ++v) {
    GstPoscomViewDetections *d = &m->views[v];
    const int w = int(std::lround(double(d->width) * out_w / in_w));
    const int h = int(std::lround(double(d->height) * out_h / in_h));
    gst_poscom_view_detections_scale(d, w, h);
  }
}

static gboolean stereo_meta_transform(GstBuffer *dest, GstMeta *meta,
                                      GstBuffer *, GQuark type, gpointer data) {
  auto *src = reinterpret_cast<GstPoscomStereoMeta *>(meta);
  const bool is_copy = GST_META_TRANSFORM_IS_COPY(type);
  const bool is_scale = GST_VIDEO_META_TRANSFORM_IS_SCALE(type);
  if (!is_copy && !is_scale)
    return FALSE;
  if (is_copy && static_cast<GstMetaTransformCopy *>(data)->region)
    return FALSE;
  GstPoscomStereoMeta *dst = gst_buffer_add_poscom_stereo_meta(
      dest, src->frame, &src->views[0], &src->views[1], src->pts[0],
      src->pts[1], src->running_time_delta, src->pairs, src->n_pairs,
      src->side_by_side);
  if (!dst)
    return FALSE;
  if (is_scale)
    stereo_meta_scale(dst, static_cast<GstVideoMetaTransform *>(data));
  return TRUE;
}

GType gst_poscom_stereo_meta_api_get_type(void) {
  static GType type = 0;
  static const gchar *tags[] = {GST_META_TAG_VIDEO_STR,
                                GST_META_TAG_VIDEO_SIZE_STR,
                                GST_META_TAG_VIDEO_ORIENTATION_STR, nullptr};
  if (g_once_init_enter(&type)) {
    GType t = gst_meta_api_type_register("GstPoscomStereoMetaAPI", tags);
    g_once_init_leave(&type, t);
  }
  return type;
}

const GstMetaInfo *gst_poscom_stereo_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi = gst_meta_register(
        GST_POSCOM_STEREO_META_API_TYPE, "GstPoscomStereoMeta",
        sizeof(GstPoscomStereoMeta), stereo_meta_init, stereo_meta_free,
        stereo_meta_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstPoscomStereoMeta *gst_buffer_add_poscom_stereo_meta(
    GstBuffer *buffer, guint64 frame, const GstPoscomViewDetections *left,
    const GstPoscomViewDetections *right, GstClockTime pts_left,
    GstClockTime pts_right, GstClockTimeDiff running_time_delta,
    const GstPoscomPair *pairs, guint n_pairs, gboolean side_by_side) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  g_return_val_if_fail(n_pairs == 0 || pairs != nullptr, nullptr);
  auto *m = reinterpret_cast<GstPoscomStereoMeta *>(
      gst_buffer_add_meta(buffer, GST_POSCOM_STEREO_META_INFO, nullptr));
  if (!m)
    return nullptr;
  m->frame = frame;
  if (left)
    gst_poscom_view_detections_copy_into(&m->views[0], left);
  if (right)
    gst_poscom_view_detections_copy_into(&m->views[1], right);
  m->views[0].view = GST_POSCOM_VIEW_LEFT;
  m->views[1].view = GST_POSCOM_VIEW_RIGHT;
  m->pts[0] = pts_left;
  m->pts[1] = pts_right;
  m->running_time_delta = running_time_delta;
  m->n_pairs = n_pairs;
  m->pairs = n_pairs ? static_cast<GstPoscomPair *>(
                           g_memdup2(pairs, sizeof(GstPoscomPair) * n_pairs))
                     : nullptr;
  m->side_by_side = side_by_side;
  return m;
}

GstPoscomStereoMeta *gst_buffer_get_poscom_stereo_meta(GstBuffer *buffer) {
  return reinterpret_cast<GstPoscomStereoMeta *>(
      gst_buffer_get_meta(buffer, GST_POSCOM_STEREO_META_API_TYPE));
}

// Accessors for bindings (GI), which cannot index the struct's C arrays.
const GstPoscomViewDetections *
gst_poscom_stereo_meta_get_view(const GstPoscomStereoMeta *meta,
                                GstPoscomView view) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  return &meta->views[view == GST_POSCOM_VIEW_RIGHT ? 1 : 0];
}

GstClockTime gst_poscom_stereo_meta_get_pts(const GstPoscomStereoMeta *meta,
                                            GstPoscomView view) {
  g_return_val_if_fail(meta != nullptr, GST_CLOCK_TIME_NONE);
  return meta->pts[view == GST_POSCOM_VIEW_RIGHT ? 1 : 0];
}

gboolean gst_poscom_stereo_meta_get_pair(const GstPoscomStereoMeta *meta,
                                         guint index, guint *left,
                                         guint *right) {
  g_return_val_if_fail(meta != nullptr, FALSE);
  if (index >= meta->n_pairs)
    return FALSE;
  if (left)
    *left = meta->pairs[index].left;
  if (right)
    *right = meta->pairs[index].right;
  return TRUE;
}

gchar *gst_poscom_stereo_meta_to_json(const GstPoscomStereoMeta *meta,
                                      GstClockTime pts) {
  return gst_poscom_stereo_meta_to_json_at(meta, pts, -1);
}

gchar *gst_poscom_stereo_meta_to_json_at(const GstPoscomStereoMeta *meta,
                                         GstClockTime pts,
                                         gint64 capture_utc_ns) {
  g_return_val_if_fail(meta != nullptr, nullptr);
  gchar *left = gst_poscom_view_detections_to_json_at(
      &meta->views[0], meta->frame, pts, capture_utc_ns);
  gchar *right = gst_poscom_view_detections_to_json_at(
      &meta->views[1], meta->frame, pts, capture_utc_ns);
  gchar *both = g_strconcat(left, "\n", right, nullptr);
  g_free(left);
  g_free(right);
  return both;
}

GstStructure *
gst_poscom_stereo_meta_to_structure(const GstPoscomStereoMeta *m) {
  g_return_val_if_fail(m != nullptr, nullptr);
  GstStructure *left =
      gst_poscom_view_detections_to_structure(&m->views[0], m->frame);
  GstStructure *right =
      gst_poscom_view_detections_to_structure(&m->views[1], m->frame);
  GstStructure *s = gst_structure_new(
      "poscom-stereo", "frame", G_TYPE_UINT64, m->frame, "left",
      GST_TYPE_STRUCTURE, left, "right", GST_TYPE_STRUCTURE, right, "pts-left",
      G_TYPE_UINT64, m->pts[0], "pts-right", G_TYPE_UINT64, m->pts[1],
      "running-time-delta", G_TYPE_INT64, m->running_time_delta, "side-by-side",
      G_TYPE_BOOLEAN, m->side_by_side, nullptr);
  gst_structure_free(left);
  gst_structure_free(right);
  GValue arr = G_VALUE_INIT;
  gst_value_array_init(&arr, m->n_pairs);
  for (guint k = 0; k < m->n_pairs; ++k) {
    GValue pair = G_VALUE_INIT;
    gst_value_array_init(&pair, 2);
    for (guint idx : {m->pairs[k].left, m->pairs[k].right}) {
      GValue v = G_VALUE_INIT;
      g_value_init(&v, G_TYPE_UINT);
      g_value_set_uint(&v, idx);
      gst_value_array_append_and_take_value(&pair, &v);
    }
    gst_value_array_append_and_take_value(&arr, &pair);
  }
  gst_structure_take_value(s, "pairs", &arr);
  return s;
}

} // extern "C"
