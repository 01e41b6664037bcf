#include "gstposcomcommon.h"

#include "poscom/core/error.h"

GType gst_poscom_view_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {
      {GST_POSCOM_VIEW_LEFT, "Left camera (camera 1 of the calibration)",
       "left"},
      {GST_POSCOM_VIEW_RIGHT, "Right camera (camera 2 of the calibration)",
       "right"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) {
    GType t = g_enum_register_static("GstPoscomView", values);
    g_once_init_leave(&type, t);
  }
  return type;
}

namespace poscom::gstelement {

Catalog catalog_or_default(const char *path) {
  if (!path || !*path)
    return Catalog::thesis_default();
  return load_catalog(path);
}

std::shared_ptr<const StereoModel> load_calibration(const char *path,
                                                    const char *property) {
  if (!path || !*path)
    throw Error(std::string(property) + ": no calibration file set");
  return load_stereo_calibration(path);
}

namespace {

// The size a stream was held to, per element (GObject data, so that no
// element struct needs a field for it).
struct HeldState {
  std::mutex lock;
  std::weak_ptr<const void> engine;
  HeldSize size;
};

HeldState &held_state(GstElement *el) {
  static const GQuark quark = g_quark_from_static_string("poscom-held-size");
  GST_OBJECT_LOCK(el);
  auto *st = static_cast<HeldState *>(g_object_get_qdata(G_OBJECT(el), quark));
  if (!st) {
    st = new HeldState;
    g_object_set_qdata_full(G_OBJECT(el), quark, st, [](gpointer p) {
      delete static_cast<HeldState *>(p);
    });
  }
  GST_OBJECT_UNLOCK(el);
  return *st;
}

} // namespace

HeldSize held_image_size(GstElement *el,
                         const std::shared_ptr<const void> &engine,
                         int calibrated_width, int calibrated_height, int width,
                         int height) {
  if (calibrated_width > 0 && calibrated_height > 0)
    return {calibrated_width, calibrated_height, false};
  HeldState &st = held_state(el);
  std::lock_guard<std::mutex> guard(st.lock);
  if (st.engine.lock() != engine) { // a new calibration: adopt afresh
    st.engine = engine;
    st.size = {width, height, true};
    GST_INFO_OBJECT(el,
                    "the calibration gives no image size: %dx%d from the "
                    "stream",
                    width, height);
  }
  return st.size;
}

gboolean caps_fit_calibration(GstElement *el,
                              const std::shared_ptr<const void> &engine,
                              int calibrated_width, int calibrated_height,
                              const std::string &calibration,
                              const GstVideoInfo *info) {
  if (calibration.empty())
    return TRUE;
  const HeldSize held =
      held_image_size(el, engine, calibrated_width, calibrated_height,
                      info->width, info->height);
  if (held.fits(info->width, info->height))
    return TRUE;
  GST_ELEMENT_ERROR(el, CORE, NEGOTIATION,
                    ("%s: image_width/image_height: %s %dx%d, the stream is "
                     "%dx%d",
                     calibration.c_str(),
                     held.from_stream ? "the file gives no size, taken as "
                                        "the first stream's"
                                      : "calibrated for",
                     held.width, held.height, info->width, info->height),
                    (nullptr));
  return FALSE;
}

std::string locked_string(GstObject *obj, gchar *const *field) {
  GST_OBJECT_LOCK(obj);
  std::string s = *field ? *field : "";
  GST_OBJECT_UNLOCK(obj);
  return s;
}

std::string str_or(const gchar *s, const char *fallback) {
  return s ? s : fallback;
}

void replace_string(gchar **field, const GValue *value) {
  g_free(*field);
  *field = g_value_dup_string(value);
}

void set_locked_string(GstObject *obj, gchar **field, const GValue *value) {
  GST_OBJECT_LOCK(obj);
  replace_string(field, value);
  GST_OBJECT_UNLOCK(obj);
}

void install_counter(GObjectClass *oc, guint id, const char *name,
                     const char *blurb, const char *nick) {
  g_object_class_install_property(
      oc, id,
      g_param_spec_uint64(
          name, nick ? nick : name, blurb, 0, G_MAXUINT64, 0,
          GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
}

void set_detection_box(GstStructure *detection, guint x, guint y, guint w,
                       guint h, int frame_width, int frame_height) {
  const double fw = frame_width > 0 ? frame_width : 1;
  const double fh = frame_height > 0 ? frame_height : 1;
  gst_structure_set(detection, "x_min", G_TYPE_DOUBLE, x / fw, "y_min",
                    G_TYPE_DOUBLE, y / fh, "x_max", G_TYPE_DOUBLE, (x + w) / fw,
                    "y_max", G_TYPE_DOUBLE, (y + h) / fh, nullptr);
}

bool answer_latency_query(GstBaseTransform *trans, GstPadDirection direction,
                          GstQuery *query, GstClockTime budget_ns,
                          gboolean *result) {
  if (direction != GST_PAD_SRC || GST_QUERY_TYPE(query) != GST_QUERY_LATENCY)
    return false;
  *result = gst_pad_peer_query(GST_BASE_TRANSFORM_SINK_PAD(trans), query);
  if (!*result)
    return true;
  gboolean live;
  GstClockTime min, max;
  gst_query_parse_latency(query, &live, &min, &max);
  min += budget_ns;
  if (GST_CLOCK_TIME_IS_VALID(max))
    max += budget_ns;
  gst_query_set_latency(query, live, min, max);
  GST_DEBUG_OBJECT(trans,
                   "latency: live %d, min %" GST_TIME_FORMAT
                   " (budget %" GST_TIME_FORMAT ")",
                   live, GST_TIME_ARGS(min), GST_TIME_ARGS(budget_ns));
  return true;
}

GstFlowReturn passthrough_output_buffer(GstBaseTransform *, GstBuffer *input,
                                        GstBuffer **outbuf) {
  *outbuf = gst_buffer_is_writable(input)
                ? input
                : gst_buffer_make_writable(gst_buffer_ref(input));
  return *outbuf ? GST_FLOW_OK : GST_FLOW_ERROR;
}

} // namespace poscom::gstelement
