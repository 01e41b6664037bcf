#include "gstposcompublishconnection.h"

#include "gstposcomcommon.h"

#define GST_CAT_DEFAULT gst_poscom_publish_debug

namespace poscom::gstelement {

namespace {

void post_connection(GstPoscomPublish *self, const MqttEvent &ev,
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

// Runs on libmosquitto's thread.
void on_mqtt_event(GstPoscomPublish *self, const MqttOptions &opt,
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

MqttOptions read_options(GstPoscomPublish *self) {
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

} // namespace

std::unique_ptr<MqttPublisher> connect_broker(GstPoscomPublish *self) {
  const MqttOptions opt = read_options(self);
  return std::make_unique<MqttPublisher>(
      opt, [self, opt](const MqttEvent &ev) { on_mqtt_event(self, opt, ev); });
}

void disconnect_broker(GstPoscomPublish *self) {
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
    return;
  if (!client->flush(std::chrono::milliseconds(timeout_ms)))
    GST_WARNING_OBJECT(self, "%" G_GUINT64_FORMAT " lines not sent at stop",
                       client->stats().queued);
  const MqttStats last = client->stats();
  client.reset(); // joins both threads: no callback after this
  std::lock_guard<std::mutex> lock(st->mutex);
  st->last = last;
}

bool config_errors_fatal(GstPoscomPublish *self) {
  GST_OBJECT_LOCK(self);
  const bool fatal =
      self->on_config_error == GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_ERROR;
  GST_OBJECT_UNLOCK(self);
  return fatal;
}

void report_config_error(GstPoscomPublish *self, const std::string &text) {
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

MqttStats current_stats(GstPoscomPublish *self) {
  GstPoscomPublishState *st = self->state;
  std::lock_guard<std::mutex> lock(st->mutex);
  return st->client ? st->client->stats() : st->last;
}

} // namespace poscom::gstelement
