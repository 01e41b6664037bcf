/**
 * SECTION:element-poscomjson
 * @title: poscomjson
 *
 * Turns the POSCOM metadata of each video buffer into JSON lines
 * (`application/x-ndjson`, the format of docs/json-lines.md): the detections of
 * each view and/or the poses, chosen by #GstPoscomJson:what. One output
 * buffer per input buffer, each line ending in a newline, timestamps
 * carried over, so the stream can go to filesink, fdsink, tcpserversink,
 * udpsink or appsink. Buffers with nothing to write are skipped and
 * counted.
 *
 * Each line carries "capture_utc", the wall-clock (UTC) capture time of the
 * frame: from a #GstReferenceTimestampMeta with caps `timestamp/x-unix` when
 * the buffer has one (v4l2src, libcamerasrc and RTP sources with RFC 7273
 * clocks add it), else from the pipeline clock: base time + running time of
 * the buffer's pts, turned into wall-clock time with the offset between the
 * clock and g_get_real_time() sampled once. null when neither is known.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc num-buffers=3 ! video/x-raw,format=GRAY8 !
 *   poscomdetect ! poscomjson ! fdsink
 * ]|
 */
#include "gstposcomjson.h"

#include "gstposcomcommon.h"

#include <string>

GST_DEBUG_CATEGORY_STATIC(gst_poscom_json_debug);
#define GST_CAT_DEFAULT gst_poscom_json_debug

enum { PROP_0, PROP_WHAT, PROP_LINES, PROP_SKIPPED };

#define DEFAULT_WHAT GST_POSCOM_JSON_WHAT_AUTO

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("application/x-ndjson"));

G_DEFINE_TYPE_WITH_CODE(GstPoscomJson, gst_poscom_json, GST_TYPE_BASE_TRANSFORM,
                        GST_DEBUG_CATEGORY_INIT(gst_poscom_json_debug,
                                                "poscomjson", 0,
                                                "POSCOM JSON lines"));
GST_ELEMENT_REGISTER_DEFINE(poscomjson, "poscomjson", GST_RANK_NONE,
                            GST_TYPE_POSCOM_JSON);

GType gst_poscom_json_what_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {
      {GST_POSCOM_JSON_WHAT_AUTO,
       "Poses when the buffer has them, else detections", "auto"},
      {GST_POSCOM_JSON_WHAT_DETECTIONS, "Detections of each view",
       "detections"},
      {GST_POSCOM_JSON_WHAT_POSES, "Poses", "poses"},
      {GST_POSCOM_JSON_WHAT_ALL, "Detections of each view, then poses", "all"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) {
    GType t = g_enum_register_static("GstPoscomJsonWhat", values);
    g_once_init_leave(&type, t);
  }
  return type;
}

static void append_line(std::string &out, gchar *line) {
  if (!line)
    return;
  out += line;
  out += '\n';
  g_free(line);
}

// Capture time from the source: ns since 1970-01-01 UTC, or -1.
static gint64 reference_utc_ns(GstBuffer *buf) {
  static GstCaps *unix_caps = gst_caps_new_empty_simple("timestamp/x-unix");
  GstReferenceTimestampMeta *m =
      gst_buffer_get_reference_timestamp_meta(buf, unix_caps);
  return m && GST_CLOCK_TIME_IS_VALID(m->timestamp) ? gint64(m->timestamp) : -1;
}

// Capture time from the pipeline clock: the clock time at which the pts is
// due (base time + running time), moved to wall-clock time by an offset
// sampled once per clock. How exact: live sources stamp buffers with the
// running time of capture (v4l2src: the driver's frame time), so the figure
// is that time plus the offset; the two clock reads behind the offset are
// back to back (a few us apart); afterwards the monotonic pipeline clock and
// the NTP-slewed wall clock drift apart by at most 500 ppm (0.5 ms per
// second of running; usually tens of ppm), and a wall-clock step after the
// sample is not followed. For non-live sources (files) it is the time the
// frame is due in the pipeline, not a capture time.
static gint64 clock_utc_ns(GstPoscomJson *self, GstClockTime pts) {
  auto *trans = GST_BASE_TRANSFORM(self);
  if (!GST_CLOCK_TIME_IS_VALID(pts) || trans->segment.format != GST_FORMAT_TIME)
    return -1;
  GstClock *clock = gst_element_get_clock(GST_ELEMENT(self));
  if (!clock)
    return -1;
  if (clock != self->utc_clock) {
    const GstClockTime now = gst_clock_get_time(clock);
    self->utc_minus_clock_ns = g_get_real_time() * 1000 - gint64(now);
    gst_object_replace(reinterpret_cast<GstObject **>(&self->utc_clock),
                       GST_OBJECT(clock));
  }
  gst_object_unref(clock);
  const GstClockTime running =
      gst_segment_to_running_time(&trans->segment, GST_FORMAT_TIME, pts);
  const GstClockTime base = gst_element_get_base_time(GST_ELEMENT(self));
  if (!GST_CLOCK_TIME_IS_VALID(running))
    return -1;
  const gint64 utc = gint64(base + running) + self->utc_minus_clock_ns;
  return utc >= 0 ? utc : -1;
}

static gint64 capture_utc_ns(GstPoscomJson *self, GstBuffer *buf) {
  const gint64 ref = reference_utc_ns(buf);
  return ref >= 0 ? ref : clock_utc_ns(self, GST_BUFFER_PTS(buf));
}

// Detection lines: both views of a stereo meta, else the single view.
static void append_detections(std::string &out, GstBuffer *buf,
                              GstClockTime pts, gint64 utc_ns) {
  if (GstPoscomStereoMeta *s = gst_buffer_get_poscom_stereo_meta(buf))
    append_line(out, gst_poscom_stereo_meta_to_json_at(s, pts, utc_ns));
  else if (GstPoscomDetectionMeta *d =
               gst_buffer_get_poscom_detection_meta(buf))
    append_line(out, gst_poscom_detection_meta_to_json_at(d, pts, utc_ns));
}

static std::string json_text(GstPoscomJson *self, GstPoscomJsonWhat what,
                             GstBuffer *buf) {
  const GstClockTime pts = GST_BUFFER_PTS(buf);
  GstPoscomPoseMeta *pose = gst_buffer_get_poscom_pose_meta(buf);
  const bool detections = what == GST_POSCOM_JSON_WHAT_DETECTIONS ||
                          what == GST_POSCOM_JSON_WHAT_ALL ||
                          (what == GST_POSCOM_JSON_WHAT_AUTO && !pose);
  const bool poses = pose && what != GST_POSCOM_JSON_WHAT_DETECTIONS;
  if (!detections && !poses)
    return {};
  const gint64 utc_ns = capture_utc_ns(self, buf);
  std::string out;
  if (detections)
    append_detections(out, buf, pts, utc_ns);
  if (poses)
    append_line(out, gst_poscom_pose_meta_to_json_at(pose, pts, utc_ns));
  return out;
}

static GstCaps *gst_poscom_json_transform_caps(GstBaseTransform *trans,
                                               GstPadDirection direction,
                                               GstCaps *, GstCaps *filter) {
  GstPad *other = direction == GST_PAD_SINK ? trans->srcpad : trans->sinkpad;
  GstCaps *caps = gst_pad_get_pad_template_caps(other);
  if (filter) {
    GstCaps *tmp =
        gst_caps_intersect_full(filter, caps, GST_CAPS_INTERSECT_FIRST);
    gst_caps_unref(caps);
    caps = tmp;
  }
  return caps;
}

// One text buffer per input buffer, or none when there is nothing to write
// (the output size is known only once the text is written, so the default
// allocate-then-transform path does not fit).
static GstFlowReturn gst_poscom_json_generate_output(GstBaseTransform *trans,
                                                     GstBuffer **outbuf) {
  auto *self = GST_POSCOM_JSON(trans);
  *outbuf = nullptr;
  GstBuffer *input = trans->queued_buf;
  trans->queued_buf = nullptr;
  if (!input)
    return GST_FLOW_OK;
  GST_OBJECT_LOCK(self);
  const GstPoscomJsonWhat what = self->what;
  GST_OBJECT_UNLOCK(self);
  const std::string text = json_text(self, what, input);
  guint n_lines = 0;
  for (char c : text)
    n_lines += c == '\n';
  if (!text.empty()) {
    gchar *data = static_cast<gchar *>(g_memdup2(text.data(), text.size()));
    *outbuf = gst_buffer_new_wrapped(data, text.size());
    gst_buffer_copy_into(*outbuf, input, GST_BUFFER_COPY_TIMESTAMPS, 0, -1);
  } else {
    GST_LOG_OBJECT(self, "nothing to write for %" GST_PTR_FORMAT, input);
  }
  gst_buffer_unref(input);
  GST_OBJECT_LOCK(self);
  self->lines += n_lines;
  self->skipped += text.empty() ? 1 : 0;
  GST_OBJECT_UNLOCK(self);
  return GST_FLOW_OK;
}

static gboolean gst_poscom_json_start(GstBaseTransform *trans) {
  auto *self = GST_POSCOM_JSON(trans);
  GST_OBJECT_LOCK(self);
  self->lines = self->skipped = 0;
  GST_OBJECT_UNLOCK(self);
  gst_object_replace(reinterpret_cast<GstObject **>(&self->utc_clock),
                     nullptr); // sample the clock offset again
  return TRUE;
}

static void gst_poscom_json_finalize(GObject *object) {
  auto *self = GST_POSCOM_JSON(object);
  gst_object_replace(reinterpret_cast<GstObject **>(&self->utc_clock), nullptr);
  G_OBJECT_CLASS(gst_poscom_json_parent_class)->finalize(object);
}

static void gst_poscom_json_set_property(GObject *object, guint prop_id,
                                         const GValue *value,
                                         GParamSpec *pspec) {
  auto *self = GST_POSCOM_JSON(object);
  if (prop_id != PROP_WHAT) {
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    return;
  }
  GST_OBJECT_LOCK(self);
  self->what = static_cast<GstPoscomJsonWhat>(g_value_get_enum(value));
  GST_OBJECT_UNLOCK(self);
}

static void gst_poscom_json_get_property(GObject *object, guint prop_id,
                                         GValue *value, GParamSpec *pspec) {
  auto *self = GST_POSCOM_JSON(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_WHAT:
    g_value_set_enum(value, self->what);
    break;
  case PROP_LINES:
    g_value_set_uint64(value, self->lines);
    break;
  case PROP_SKIPPED:
    g_value_set_uint64(value, self->skipped);
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_poscom_json_init(GstPoscomJson *self) {
  self->what = DEFAULT_WHAT;
  self->lines = self->skipped = 0;
  self->utc_clock = nullptr;
  self->utc_minus_clock_ns = 0;
}

static void gst_poscom_json_class_init(GstPoscomJsonClass *klass) {
  auto *oc = G_OBJECT_CLASS(klass);
  auto *ec = GST_ELEMENT_CLASS(klass);
  auto *tc = GST_BASE_TRANSFORM_CLASS(klass);
  oc->set_property = gst_poscom_json_set_property;
  oc->get_property = gst_poscom_json_get_property;
  oc->finalize = gst_poscom_json_finalize;
  g_object_class_install_property(
      oc, PROP_WHAT,
      g_param_spec_enum("what", "What", "Which metadata to write",
                        GST_TYPE_POSCOM_JSON_WHAT, DEFAULT_WHAT,
                        GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                    GST_PARAM_MUTABLE_PLAYING)));
  using poscom::gstelement::install_counter;
  install_counter(oc, PROP_LINES, "lines", "JSON lines written", "Lines");
  install_counter(oc, PROP_SKIPPED, "skipped",
                  "Buffers without the requested metadata", "Skipped");
  gst_element_class_add_static_pad_template(ec, &sink_template);
  gst_element_class_add_static_pad_template(ec, &src_template);
  gst_element_class_set_static_metadata(
      ec, "POSCOM JSON lines", "Formatter/Metadata",
      "Writes target detections and poses as JSON lines", "POSCOM developers");
  tc->transform_caps = gst_poscom_json_transform_caps;
  tc->generate_output = gst_poscom_json_generate_output;
  tc->start = gst_poscom_json_start;
  gst_type_mark_as_plugin_api(GST_TYPE_POSCOM_JSON_WHAT, GstPluginAPIFlags(0));
}
