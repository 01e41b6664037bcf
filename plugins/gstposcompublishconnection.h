// The connection of poscompublish to its MQTT broker: the client built
// from the element's properties, what its events post on the bus
// (connected / disconnected messages, setup mistakes as errors or
// warnings), its counters, and its flush at stop. The C++ state of the
// element (GstPoscomPublish::state) is defined here.
#pragma once

#include "gstposcommqtt.h"
#include "gstposcompublish.h"

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

GST_DEBUG_CATEGORY_EXTERN(gst_poscom_publish_debug);

struct _GstPoscomPublishState {
  std::mutex mutex; // guards client and last (start/stop vs get_property)
  std::unique_ptr<poscom::gstelement::MqttPublisher> client;
  poscom::gstelement::MqttStats last; // the counters of the client stop() ended
  std::string topic, target_prefix;
  std::string rig;                   // the rig of the topics
  const char *rig_checked = nullptr; // the poses' rig last compared with it
  bool retain_targets = true;
  std::atomic<bool> warned{false}; // one report per start for a refusal
};

namespace poscom::gstelement {

/// A new client for the broker the properties name, connecting (its events
/// posted on the bus); throws MqttConfigError for a setup mistake.
std::unique_ptr<MqttPublisher> connect_broker(GstPoscomPublish *self);

/// PAUSED -> READY: waits up to flush-timeout for the queued lines, then
/// ends the client (no callback after this) and keeps its counters.
void disconnect_broker(GstPoscomPublish *self);

/// Whether a setup mistake stops the pipeline (on-config-error=error).
bool config_errors_fatal(GstPoscomPublish *self);

/// A setup mistake: an error that stops the pipeline, or a warning, as
/// on-config-error says.
void report_config_error(GstPoscomPublish *self, const std::string &text);

/// The counters of the client, or of the last one stopped.
MqttStats current_stats(GstPoscomPublish *self);

} // namespace poscom::gstelement
