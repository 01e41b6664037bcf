/**
 * SECTION:element-poscompublish
 * @title: poscompublish
 *
 * Publishes the poses of each video buffer to an MQTT broker, one JSON line
 * per frame (the line poscomjson writes, docs/json-lines.md) on
 * #GstPoscomPublish:topic (default `poscom/<rig>/poses`), and with
 * #GstPoscomPublish:retain-targets the last pose of each target, retained,
 * on `poscom/<rig>/targets/<id>` (a client that connects later gets every
 * target's last pose at once).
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
 *   poscomlocate calibration=calib.yml !
 *   poscompublish host=broker.local rig=cell3 qos=1 ! fakesink
 * ]|
 * and on the other side `mosquitto_sub -h broker.local -t 'poscom/cell3/#'`.
 */
#include "gstposcompublish.h"

#include "gstposcommqtt.h"

#include <atomic>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

GST_DEBUG_CATEGORY_STATIC(gst_poscom_publish_debug);
#define GST_CAT_DEFAULT gst_poscom_publish_debug

using poscom::gstelement::MqttConfigError;
using poscom::gstelement::MqttEvent;
using poscom::gstelement::MqttOptions;
using poscom::gstelement::MqttPublisher;
using poscom::gstelement::MqttStats;

struct _GstPoscomPublishState {
  std::mutex mutex; // guards client and last (start/stop vs get_property)
  std::unique_ptr<MqttPublisher> client;
  MqttStats last; // the counters of the client stop() ended
  std::string topic, target_prefix;
  bool retain_targets = true;
  std::atomic<bool> warned{false}; // one report per start for a refusal
};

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

static std::string str_or(const gchar *s, const char *fallback = "") {
  return s ? s : fallback;
}

static std::string default_topic(const gchar *rig) {
  return "poscom/" + str_or(rig) + "/poses";
}

// ---- bus messages ---------------------------------------------------------

static void post_connection(GstPoscomPublish *self, const MqttEvent &ev,
                            const MqttOptions &opt) {
  GstStructure *s =
      ev.kind == MqttEvent::kConnected
          ? gst_structure_new("poscompublish-connected", "host", G_TYPE_STRING,
                              opt.host.c_str(), "port", G_TYPE_INT, opt.port,
                              "reconnects", G_TYPE_UINT64,
                              guint64(ev.reconnects), nullptr)
          : gst_structure_new("poscompublish-disconnected", "host",
                              G_TYPE_STRING, opt.host.c_str(), "port",
                              G_TYPE_INT, opt.port, "code", G_TYPE_INT, ev.code,
                              "reason", G_TYPE_STRING, ev.text.c_str(),
                              nullptr);
  gst_element_post_message(GST_ELEMENT(self),
                           gst_message_new_element(GST_OBJECT(self), s));
}

static bool config_errors_fatal(GstPoscomPublish *self) {
  GST_OBJECT_LOCK(self);
  const bool fatal =
      self->on_config_error == GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_ERROR;
  GST_OBJECT_UNLOCK(self);
  return fatal;
}

// A setup mistake: an error that stops the pipeline, or a warning.
static void report_config_error(GstPoscomPublish *self,
                                const std::string &text) {
  const std::string hint =
      "check the host, port, username, password, tls-* and topic "
      "properties of " +
      std::string(GST_OBJECT_NAME(self));
  if (config_errors_fatal(self)) {
    g_atomic_int_set(&self->failed, 1);
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", text.c_str()),
                      ("%s", hint.c_str()));
  } else {
    GST_ELEMENT_WARNING(self, RESOURCE, SETTINGS,
                        ("%s; retrying", text.c_str()), ("%s", hint.c_str()));
  }
}

// Runs on libmosquitto's thread.
static void on_mqtt_event(GstPoscomPublish *self, const MqttOptions &opt,
                          const MqttEvent &ev) {
  GstPoscomPublishState *st = self->state;
  if (ev.kind == MqttEvent::kRefused) {
    if (!st->warned.exchange(true))
      report_config_error(self,
                          ev.code == 0 || ev.text.rfind("MQTT", 0) == 0
                              ? ev.text
                              : "MQTT broker " + opt.host + ":" +
                                    std::to_string(opt.port) +
                                    " refused the connection: " + ev.text);
    return;
  }
  if (ev.kind == MqttEvent::kConnected)
    st->warned = false;
  GST_INFO_OBJECT(self, "%s %s:%d (%s)",
                  ev.kind == MqttEvent::kConnected ? "connected to"
                                                   : "disconnected from",
                  opt.host.c_str(), opt.port, ev.text.c_str());
  post_connection(self, ev, opt);
}

// ---- start / stop ---------------------------------------------------------

static MqttOptions read_options(GstPoscomPublish *self) {
  MqttOptions o;
  GST_OBJECT_LOCK(self);
  o.host = str_or(self->host);
  o.port = self->port;
  o.client_id = str_or(self->client_id);
  o.username = str_or(self->username);
  o.password = str_or(self->password);
  o.tls_ca_file = str_or(self->tls_ca_file);
  o.tls_cert_file = str_or(self->tls_cert_file);
  o.tls_key_file = str_or(self->tls_key_file);
  o.qos = int(self->qos);
  o.keepalive_s = int(self->keepalive_s);
  o.reconnect_delay_max_s = int(self->reconnect_delay_max_s);
  o.max_queue = self->max_queue;
  o.retry_lookup =
      self->on_config_error == GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_WARNING;
  o.stop_on_refusal = !o.retry_lookup;
  GST_OBJECT_UNLOCK(self);
  return o;
}

static void read_topics(GstPoscomPublish *self, GstPoscomPublishState *st) {
  GST_OBJECT_LOCK(self);
  const std::string rig = str_or(self->rig);
  st->topic = self->topic ? self->topic : default_topic(self->rig);
  st->retain_targets = self->retain_targets;
  GST_OBJECT_UNLOCK(self);
  st->target_prefix = "poscom/" + rig + "/targets/";
  if (rig.empty() || rig.find('/') != std::string::npos)
    throw MqttConfigError("rig '" + rig +
                          "' must be a non-empty name without '/'");
  MqttPublisher::check_topic(st->topic);
  if (st->retain_targets)
    MqttPublisher::check_topic(st->target_prefix + "0");
}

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
    const MqttOptions opt = read_options(self);
    auto client =
        std::make_unique<MqttPublisher>(opt, [self, opt](const MqttEvent &ev) {
          on_mqtt_event(self, opt, ev);
        });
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
  auto *self = GST_POSCOM_PUBLISH(trans);
  GstPoscomPublishState *st = self->state;
  GST_OBJECT_LOCK(self);
  const guint timeout_ms = self->flush_timeout_ms;
  GST_OBJECT_UNLOCK(self);
  std::unique_ptr<MqttPublisher> client;
  {
    std::lock_guard<std::mutex> lock(st->mutex);
    client = std::move(st->client);
  }
  if (!client)
    return TRUE;
  if (!client->flush(std::chrono::milliseconds(timeout_ms)))
    GST_WARNING_OBJECT(self, "%" G_GUINT64_FORMAT " lines not sent at stop",
                       client->stats().queued);
  const MqttStats last = client->stats();
  client.reset(); // joins both threads: no callback after this
  std::lock_guard<std::mutex> lock(st->mutex);
  st->last = last;
  return TRUE;
}

// ---- the streaming thread -------------------------------------------------

// The frame's line with only target k, without "reasons" (they are about
// the frame): every other field of the shared writer stays as it is.
static std::string target_line(const nlohmann::json &frame, size_t k) {
  nlohmann::json one = frame;
  one["targets"] = nlohmann::json::array({frame.at("targets").at(k)});
  one.erase("reasons");
  return one.dump();
}

static void publish_targets(GstPoscomPublishState *st,
                            const std::string &line) {
  const nlohmann::json frame = nlohmann::json::parse(line);
  const auto targets = frame.find("targets");
  if (targets == frame.end() || !targets->is_array())
    return;
  for (size_t k = 0; k < targets->size(); ++k)
    st->client->enqueue(st->target_prefix +
                            std::to_string((*targets)[k].at("id").get<int>()),
                        target_line(frame, k), true);
}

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
  try {
    gchar *c_line = gst_poscom_pose_meta_to_json(meta, GST_BUFFER_PTS(buf));
    std::string line = c_line ? c_line : "";
    g_free(c_line);
    if (line.empty())
      return GST_FLOW_OK;
    if (st->retain_targets && meta->n_poses > 0)
      publish_targets(st, line);
    st->client->enqueue(st->topic, std::move(line), false);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED,
                      ("Could not publish the poses: %s", e.what()), (nullptr));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}

// ---- properties -----------------------------------------------------------

static void set_string(GstPoscomPublish *self, gchar **field,
                       const GValue *value) {
  GST_OBJECT_LOCK(self);
  g_free(*field);
  *field = g_value_dup_string(value);
  GST_OBJECT_UNLOCK(self);
}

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
    set_string(self, field, value);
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

static MqttStats current_stats(GstPoscomPublish *self) {
  GstPoscomPublishState *st = self->state;
  std::lock_guard<std::mutex> lock(st->mutex);
  return st->client ? st->client->stats() : st->last;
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

static void install_counter(GObjectClass *oc, guint id, const char *name,
                            const char *blurb) {
  g_object_class_install_property(
      oc, id,
      g_param_spec_uint64(
          name, name, blurb, 0, G_MAXUINT64, 0,
          GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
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
                 "poscom/<rig>/targets/<id> (no '/')",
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
