// One MQTT client for the tools (poscom-fuse): subscribes to topic patterns
// and publishes. libmosquitto's own thread does the network, the
// reconnects (backoff 1 s doubling to 10 s) and re-subscribing; messages
// received wait in a queue until the caller takes them, stamped with their
// arrival time (steady clock: waits measured with it survive a step of the
// wall clock).
#pragma once

#include "poscom/core/error.h"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

struct mosquitto;
struct mosquitto_message;

namespace poscom {

struct MqttLinkOptions {
  std::string host = "localhost";
  int port = 1883;
  /// Empty: a random id and a clean session. Given: a persistent session,
  /// so that the broker keeps QoS 1 messages while the tool restarts.
  std::string client_id;
  std::string username, password;
  std::string tls_ca_file; ///< TLS when given
  int qos = 1;
  int keepalive_s = 30;
};

struct MqttMessage {
  std::string topic, payload;
  std::chrono::steady_clock::time_point arrival;
};

class MqttLink {
public:
  /// Connects, waiting up to 5 s for the broker's answer; throws
  /// poscom::Error naming the broker when it cannot be reached or refuses
  /// the client (credentials, client id).
  MqttLink(MqttLinkOptions opts, std::vector<std::string> subscriptions);
  ~MqttLink();
  MqttLink(const MqttLink &) = delete;
  MqttLink &operator=(const MqttLink &) = delete;

  /// The messages received so far, waiting up to `timeout` for the first.
  std::vector<MqttMessage> take(std::chrono::milliseconds timeout);
  /// Queues a message (libmosquitto sends it; QoS 1 is resent after a
  /// reconnect). False when libmosquitto refused it.
  bool publish(const std::string &topic, const std::string &payload,
               bool retain = false);
  /// Connection events since the last call, as lines for the user.
  std::vector<std::string> take_events();
  /// Why the broker refused the client on a reconnect ("" while it has
  /// not): the tool cannot go on.
  std::string refusal() const;
  /// Waits until every message published so far was sent (QoS 0) or
  /// acknowledged (QoS 1, 2), at most `timeout`; false when some were not.
  bool drain(std::chrono::milliseconds timeout);

  uint64_t received() const;
  uint64_t reconnects() const;

private:
  static void on_connect(mosquitto *, void *self, int rc);
  static void on_disconnect(mosquitto *, void *self, int rc);
  static void on_subscribe(mosquitto *, void *self, int mid, int count,
                           const int *granted_qos);
  static void on_message(mosquitto *, void *self,
                         const mosquitto_message *message);
  static void on_publish(mosquitto *, void *self, int mid);
  void wait_for_connack();

  MqttLinkOptions opts_;
  std::vector<std::string> subscriptions_;
  mosquitto *mosq_ = nullptr;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<MqttMessage> inbox_;
  std::vector<std::string> events_;
  uint64_t received_ = 0, connections_ = 0;
  uint64_t published_ = 0, delivered_ = 0;
  std::string refusal_;
};

} // namespace poscom
