/**
 * SECTION:element-poscompublish
 * @title: poscompublish
 *
 * Publishes the poses of each video buffer to an MQTT broker, one JSON line
 * per frame (the line poscomjson writes, docs/json-lines.md) on
 * #GstPoscomPublish:topic (default `poscom/<rig>/poses`), and with
 * #GstPoscomPublish:retain-targets the last pose of each target, retained,
 * on `poscom/<rig>/targets/<id>` (a client that connects later gets every
 * target's last pose at once). Poses named by another rig than
 * #GstPoscomPublish:rig (poscomlocate rig=) get one warning per rig name.
 *
 * A pass-through transform: the video goes on unchanged (to poscomoverlay,
 * a recording, a display), and the element never holds it up. Lines wait in
 * a bounded queue (#GstPoscomPublish:max-queue); when the broker is slow or
 * gone the oldest are dropped and counted. libmosquitto's thread reconnects
 * with backoff (1 s, then growing to #GstPoscomPublish:reconnect-delay-max).
 *
 * Element messages on the bus: `poscompublish-connected` (host, port,
 * reconnects) and `poscompublish-disconnected` (host, port, code, reason).
 * An unresolvable host, refused credentials, an unreadable TLS file, a
 * failed TLS handshake (an untrusted certificate) or a bad topic is an
 * error, or a warning with the element retrying, as
 * #GstPoscomPublish:on-config-error says (after a failed TLS handshake
 * libmosquitto does not retry). A broker that is down is neither: the
 * element retries and says so with the messages above.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 multifilesrc location=left_%04d.png ! pngdec ! poscomdetect !
 *   s.sink_0 multifilesrc location=right_%04d.png ! pngdec !
 *   poscomdetect view=right ! s.sink_1 poscomstereo name=s !
 *   poscomlocate calibration=calib.yml rig=cell3 !
 *   poscompublish host=broker.local rig=cell3 qos=1 ! fakesink
 * ]|
 * and on the other side `mosquitto_sub -h broker.local -t 'poscom/cell3/#'`.
 */
#include "gstposcompublish.h"

#include "gstposcomcommon.h"
#include "gstposcompublishconnection.h"
#include "gstposcompublishtopics.h"

#include <memory>
#include <mutex>
#include <string>

GST_DEBUG_CATEGORY(gst_poscom_publish_debug);
#define GST_CAT_DEFAULT gst_poscom_publish_debug

using namespace poscom::gstelement;

enum {
  PROP_0,
  PROP_HOST,
  PROP_PORT,
  PROP_RIG,
  PROP_TOPIC,
  PROP_RETAIN_TARGETS,
  PROP_QOS,
  PROP_CLIENT_ID,
  PROP_USERNAME,
  PROP_PASSWORD,
  PROP_TLS_CA_FILE,
  PROP_TLS_CERT_FILE,
  PROP_TLS_KEY_FILE,
  PROP_KEEPALIVE,
  PROP_RECONNECT_DELAY_MAX,
  PROP_MAX_QUEUE,
  PROP_FLUSH_TIMEOUT,
  PROP_ON_CONFIG_ERROR,
  PROP_PUBLISHED,
  PROP_DROPPED,
  PROP_RECONNECTS,
  PROP_QUEUED,
  PROP_SKIPPED,
  PROP_CONNECTED,
};

#define DEFAULT_HOST "localhost"
#define DEFAULT_PORT 1883
#define DEFAULT_RIG "rig1"
#define DEFAULT_QOS 1
#define DEFAULT_KEEPALIVE 30
#define DEFAULT_RECONNECT_DELAY_MAX 10
// 10 s of lines at 10 fps: a short broker restart loses nothing.
#define DEFAULT_MAX_QUEUE 100
#define DEFAULT_FLUSH_TIMEOUT 1000
#define DEFAULT_ON_CONFIG_ERROR GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_ERROR

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);

G_DEFINE_TYPE_WITH_CODE(GstPoscomPublish, gst_poscom_publish,
                        GST_TYPE_BASE_TRANSFORM,
                        GST_DEBUG_CATEGORY_INIT(gst_poscom_publish_debug,
                                                "poscompublish", 0,
                                                "POSCOM poses to MQTT"));
GST_ELEMENT_REGISTER_DEFINE(poscompublish, "poscompublish", GST_RANK_NONE,
                            GST_TYPE_POSCOM_PUBLISH);

GType gst_poscom_publish_on_config_error_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {
      {GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_ERROR,
       "Post an error (the pipeline stops)", "error"},
      {GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_WARNING,
       "Post a warning and keep retrying", "warning"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) {
    GType t = g_enum_register_static("GstPoscomPublishOnConfigError", values);
    g_once_init_leave(&type, t);
  }
  return type;
}

// ---- start / stop ---------------------------------------------------------

static gboolean gst_poscom_publish_start(GstBaseTransform *trans) {
  auto *self = GST_POSCOM_PUBLISH(trans);
  GstPoscomPublishState *st = self->state;
  g_atomic_int_set(&self->failed, 0);
  GST_OBJECT_LOCK(self);
  self->skipped = 0;
  GST_OBJECT_UNLOCK(self);
  st->warned = false;
  try {
    read_topics(self, st);
    auto client = connect_broker(self);
    std::lock_guard<std::mutex> lock(st->mutex);
    st->client = std::move(client);
    st->last = MqttStats{};
  } catch (const MqttConfigError &e) {
    report_config_error(self, e.what());
    return !config_errors_fatal(self);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, LIBRARY, INIT, ("MQTT client: %s", e.what()),
                      (nullptr));
    return FALSE;
  }
  return TRUE;
}

static gboolean gst_poscom_publish_stop(GstBaseTransform *trans) {
  disconnect_broker(GST_POSCOM_PUBLISH(trans));
  return TRUE;
}

// ---- the streaming thread -------------------------------------------------

static GstFlowReturn gst_poscom_publish_transform_ip(GstBaseTransform *trans,
                                                     GstBuffer *buf) {
  auto *self = GST_POSCOM_PUBLISH(trans);
  GstPoscomPublishState *st = self->state;
  if (g_atomic_int_get(&self->failed))
    return GST_FLOW_ERROR;
  GstPoscomPoseMeta *meta = gst_buffer_get_poscom_pose_meta(buf);
  if (!meta || !st->client) {
    GST_OBJECT_LOCK(self);
    self->skipped += meta ? 0 : 1;
    GST_OBJECT_UNLOCK(self);
    return GST_FLOW_OK;
  }
  // Poses of rig A under poscom/B/... would reach B's subscribers: said
  // once per rig name (interned: a pointer compare per frame).
  if (meta->rig && meta->rig != st->rig_checked) {
    st->rig_checked = meta->rig;
    if (st->rig != meta->rig)
      GST_ELEMENT_WARNING(
          self, STREAM, FORMAT,
          ("Poses of rig '%s' published under the topics of rig '%s'",
           meta->rig, st->rig.c_str()),
          ("set poscompublish rig=%s (or poscomlocate rig=%s)", meta->rig,
           st->rig.c_str()));
  }
  try {
    gchar *c_line = gst_poscom_pose_meta_to_json(meta, GST_BUFFER_PTS(buf));
    std::string line = c_line ? c_line : "";
    g_free(c_line);
    if (line.empty())
      return GST_FLOW_OK;
    enqueue_frame(st, std::move(line), meta->n_poses > 0);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED,
                      ("Could not publish the poses: %s", e.what()), (nullptr));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}

// ---- properties -----------------------------------------------------------

static gchar **string_field(GstPoscomPublish *self, guint prop_id) {
  switch (prop_id) {
  case PROP_HOST:
    return &self->host;
  case PROP_RIG:
    return &self->rig;
  case PROP_TOPIC:
    return &self->topic;
  case PROP_CLIENT_ID:
    return &self->client_id;
  case PROP_USERNAME:
    return &self->username;
  case PROP_PASSWORD:
    return &self->password;
  case PROP_TLS_CA_FILE:
    return &self->tls_ca_file;
  case PROP_TLS_CERT_FILE:
    return &self->tls_cert_file;
  case PROP_TLS_KEY_FILE:
    return &self->tls_key_file;
  default:
    return nullptr;
  }
}

static void gst_poscom_publish_set_property(GObject *object, guint prop_id,
                                            const GValue *value,
                                            GParamSpec *pspec) {
  auto *self = GST_POSCOM_PUBLISH(object);
  if (gchar **field = string_field(self, prop_id)) {
    set_locked_string(GST_OBJECT(self), field, value);
    return;
  }
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_PORT:
    self->port = g_value_get_int(value);
    break;
  case PROP_RETAIN_TARGETS:
    self->retain_targets = g_value_get_boolean(value);
    break;
  case PROP_QOS:
    self->qos = g_value_get_uint(value);
    break;
  case PROP_KEEPALIVE:
    self->keepalive_s = g_value_get_uint(value);
    break;
  case PROP_RECONNECT_DELAY_MAX:
    self->reconnect_delay_max_s = g_value_get_uint(value);
    break;
  case PROP_MAX_QUEUE:
    self->max_queue = g_value_get_uint(value);
    break;
  case PROP_FLUSH_TIMEOUT:
    self->flush_timeout_ms = g_value_get_uint(value);
    break;
  case PROP_ON_CONFIG_ERROR:
    self->on_config_error =
        static_cast<GstPoscomPublishOnConfigError>(g_value_get_enum(value));
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

static bool get_counter(GstPoscomPublish *self, guint prop_id, GValue *value) {
  if (prop_id < PROP_PUBLISHED || prop_id == PROP_SKIPPED)
    return false;
  const MqttStats s = current_stats(self);
  switch (prop_id) {
  case PROP_PUBLISHED:
    g_value_set_uint64(value, s.published);
    break;
  case PROP_DROPPED:
    g_value_set_uint64(value, s.dropped);
    break;
  case PROP_RECONNECTS:
    g_value_set_uint64(value, s.reconnects);
    break;
  case PROP_QUEUED:
    g_value_set_uint64(value, s.queued);
    break;
  case PROP_CONNECTED:
    g_value_set_boolean(value, s.connected);
    break;
  default:
    return false;
  }
  return true;
}

static void gst_poscom_publish_get_property(GObject *object, guint prop_id,
                                            GValue *value, GParamSpec *pspec) {
  auto *self = GST_POSCOM_PUBLISH(object);
  if (get_counter(self, prop_id, value))
    return;
  GST_OBJECT_LOCK(self);
  if (prop_id == PROP_TOPIC) {
    g_value_take_string(
        value, self->topic ? g_strdup(self->topic)
                           : g_strdup(default_topic(self->rig).c_str()));
  } else if (gchar **field = string_field(self, prop_id)) {
    g_value_set_string(value, *field);
  } else {
    switch (prop_id) {
    case PROP_PORT:
      g_value_set_int(value, self->port);
      break;
    case PROP_RETAIN_TARGETS:
      g_value_set_boolean(value, self->retain_targets);
      break;
    case PROP_QOS:
      g_value_set_uint(value, self->qos);
      break;
    case PROP_KEEPALIVE:
      g_value_set_uint(value, self->keepalive_s);
      break;
    case PROP_RECONNECT_DELAY_MAX:
      g_value_set_uint(value, self->reconnect_delay_max_s);
      break;
    case PROP_MAX_QUEUE:
      g_value_set_uint(value, self->max_queue);
      break;
    case PROP_FLUSH_TIMEOUT:
      g_value_set_uint(value, self->flush_timeout_ms);
      break;
    case PROP_ON_CONFIG_ERROR:
      g_value_set_enum(value, self->on_config_error);
      break;
    case PROP_SKIPPED:
      g_value_set_uint64(value, self->skipped);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
    }
  }
  GST_OBJECT_UNLOCK(self);
}

// ---- GObject --------------------------------------------------------------

static void gst_poscom_publish_init(GstPoscomPublish *self) {
  self->host = g_strdup(DEFAULT_HOST);
  self->port = DEFAULT_PORT;
  self->rig = g_strdup(DEFAULT_RIG);
  self->topic = nullptr;
  self->retain_targets = TRUE;
  self->qos = DEFAULT_QOS;
  self->client_id = self->username = self->password = nullptr;
  self->tls_ca_file = self->tls_cert_file = self->tls_key_file = nullptr;
  self->keepalive_s = DEFAULT_KEEPALIVE;
  self->reconnect_delay_max_s = DEFAULT_RECONNECT_DELAY_MAX;
  self->max_queue = DEFAULT_MAX_QUEUE;
  self->flush_timeout_ms = DEFAULT_FLUSH_TIMEOUT;
  self->on_config_error = DEFAULT_ON_CONFIG_ERROR;
  self->skipped = 0;
  self->failed = 0;
  self->state = new GstPoscomPublishState();
  gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(self), TRUE);
}

static void gst_poscom_publish_finalize(GObject *object) {
  auto *self = GST_POSCOM_PUBLISH(object);
  delete self->state;
  for (gchar *s : {self->host, self->rig, self->topic, self->client_id,
                   self->username, self->password, self->tls_ca_file,
                   self->tls_cert_file, self->tls_key_file})
    g_free(s);
  G_OBJECT_CLASS(gst_poscom_publish_parent_class)->finalize(object);
}

static GParamFlags rw_ready() {
  return GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                     GST_PARAM_MUTABLE_READY);
}

static void install_string(GObjectClass *oc, guint id, const char *name,
                           const char *blurb, const char *def) {
  g_object_class_install_property(
      oc, id, g_param_spec_string(name, name, blurb, def, rw_ready()));
}

static void install_uint(GObjectClass *oc, guint id, const char *name,
                         const char *blurb, guint lo, guint hi, guint def) {
  g_object_class_install_property(
      oc, id, g_param_spec_uint(name, name, blurb, lo, hi, def, rw_ready()));
}

static void install_connection_properties(GObjectClass *oc) {
  install_string(oc, PROP_HOST, "host", "MQTT broker host name or address",
                 DEFAULT_HOST);
  g_object_class_install_property(
      oc, PROP_PORT,
      g_param_spec_int("port", "port", "MQTT broker TCP port (8883 for TLS)", 1,
                       65535, DEFAULT_PORT, rw_ready()));
  install_string(oc, PROP_CLIENT_ID, "client-id",
                 "MQTT client id (NULL: one chosen by libmosquitto)", nullptr);
  install_string(oc, PROP_USERNAME, "username",
                 "MQTT user name (NULL: anonymous)", nullptr);
  install_string(oc, PROP_PASSWORD, "password", "MQTT password", nullptr);
  install_string(oc, PROP_TLS_CA_FILE, "tls-ca-file",
                 "PEM file of the CA that signed the broker's certificate; "
                 "set, the connection uses TLS",
                 nullptr);
  install_string(oc, PROP_TLS_CERT_FILE, "tls-cert-file",
                 "PEM client certificate (with tls-key-file)", nullptr);
  install_string(oc, PROP_TLS_KEY_FILE, "tls-key-file",
                 "PEM private key of tls-cert-file (unencrypted)", nullptr);
  install_uint(oc, PROP_KEEPALIVE, "keepalive",
               "Seconds between MQTT pings when idle", 5, 65535,
               DEFAULT_KEEPALIVE);
  install_uint(oc, PROP_RECONNECT_DELAY_MAX, "reconnect-delay-max",
               "Longest wait between reconnect attempts, seconds (the "
               "first waits 1 s, then 4, 9, ...)",
               1, 3600, DEFAULT_RECONNECT_DELAY_MAX);
  g_object_class_install_property(
      oc, PROP_ON_CONFIG_ERROR,
      g_param_spec_enum("on-config-error", "on-config-error",
                        "What an unresolvable host, refused credentials, an "
                        "unreadable TLS file or a bad topic does",
                        GST_TYPE_POSCOM_PUBLISH_ON_CONFIG_ERROR,
                        DEFAULT_ON_CONFIG_ERROR, rw_ready()));
}

static void install_topic_properties(GObjectClass *oc) {
  install_string(oc, PROP_RIG, "rig",
                 "Rig name in the topics poscom/<rig>/poses and "
                 "poscom/<rig>/targets/<id> (letters, digits, '-', '_', '.')",
                 DEFAULT_RIG);
  install_string(oc, PROP_TOPIC, "topic",
                 "Topic of the frame lines (NULL: poscom/<rig>/poses)",
                 nullptr);
  g_object_class_install_property(
      oc, PROP_RETAIN_TARGETS,
      g_param_spec_boolean("retain-targets", "retain-targets",
                           "Also publish each target's last pose, retained, "
                           "on poscom/<rig>/targets/<id>",
                           TRUE, rw_ready()));
  install_uint(oc, PROP_QOS, "qos",
               "MQTT quality of service: 0 at most once, 1 at least once, 2 "
               "exactly once",
               0, 2, DEFAULT_QOS);
  install_uint(oc, PROP_MAX_QUEUE, "max-queue",
               "Messages waiting for the broker; when full the oldest is "
               "dropped (and counted)",
               1, 1000000, DEFAULT_MAX_QUEUE);
  install_uint(oc, PROP_FLUSH_TIMEOUT, "flush-timeout",
               "At stop, how long to wait for queued messages to go out, ms", 0,
               60000, DEFAULT_FLUSH_TIMEOUT);
}

static void install_statistics(GObjectClass *oc) {
  install_counter(oc, PROP_PUBLISHED, "published",
                  "Messages sent (QoS 0) or acknowledged by the broker");
  install_counter(oc, PROP_DROPPED, "dropped",
                  "Messages dropped because the queue was full");
  install_counter(oc, PROP_RECONNECTS, "reconnects",
                  "Connections to the broker after the first");
  install_counter(oc, PROP_QUEUED, "queued",
                  "Messages waiting now (queued or not yet acknowledged)");
  install_counter(oc, PROP_SKIPPED, "skipped",
                  "Buffers without a pose meta (nothing published)");
  g_object_class_install_property(
      oc, PROP_CONNECTED,
      g_param_spec_boolean(
          "connected", "connected", "Connected to the broker now", FALSE,
          GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
}

static void gst_poscom_publish_class_init(GstPoscomPublishClass *klass) {
  auto *oc = G_OBJECT_CLASS(klass);
  auto *ec = GST_ELEMENT_CLASS(klass);
  auto *tc = GST_BASE_TRANSFORM_CLASS(klass);
  oc->set_property = gst_poscom_publish_set_property;
  oc->get_property = gst_poscom_publish_get_property;
  oc->finalize = gst_poscom_publish_finalize;
  install_connection_properties(oc);
  install_topic_properties(oc);
  install_statistics(oc);
  gst_element_class_add_static_pad_template(ec, &sink_template);
  gst_element_class_add_static_pad_template(ec, &src_template);
  gst_element_class_set_static_metadata(
      ec, "POSCOM MQTT publisher", "Filter/Metadata/Network",
      "Publishes each frame's target poses to an MQTT broker, video passed "
      "through",
      "POSCOM developers");
  tc->start = gst_poscom_publish_start;
  tc->stop = gst_poscom_publish_stop;
  tc->transform_ip = gst_poscom_publish_transform_ip;
  tc->transform_ip_on_passthrough = TRUE;
  gst_type_mark_as_plugin_api(GST_TYPE_POSCOM_PUBLISH_ON_CONFIG_ERROR,
                              GstPluginAPIFlags(0));
}
