// An MQTT publisher that never blocks its caller: lines go into a bounded
// queue (the oldest dropped and counted when the broker is slow or gone), a
// sender thread hands them to libmosquitto while connected, and
// libmosquitto's own thread (mosquitto_loop_start) does the network and the
// reconnects with backoff. Used by poscompublish; no GStreamer in here.
#pragma once

#include "poscom/core/error.h"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

struct mosquitto;

namespace poscom::gstelement {

struct MqttOptions {
  std::string host = "localhost";
  int port = 1883;
  std::string client_id; ///< empty: the broker's random id, clean session
  std::string username, password;
  std::string tls_ca_file, tls_cert_file, tls_key_file; ///< TLS when CA set
  int qos = 1;
  int keepalive_s = 30;
  int reconnect_delay_max_s = 10; ///< backoff 1, 2, 4 ... s up to this
  size_t max_queue = 100;         ///< lines waiting for the broker
  /// An unresolvable host: keep retrying (an event) instead of throwing.
  bool retry_lookup = false;
  /// Refused credentials: stop retrying (the user must fix them).
  bool stop_on_refusal = true;
};

struct MqttStats {
  uint64_t published = 0;  ///< sent (QoS 0) or acknowledged (QoS 1, 2)
  uint64_t dropped = 0;    ///< oldest lines pushed out of a full queue
  uint64_t reconnects = 0; ///< connections after the first
  uint64_t queued = 0;     ///< waiting now, in the queue or in flight
  bool connected = false;
};

/// What the connection did; delivered on libmosquitto's thread.
struct MqttEvent {
  /// kRefused: the broker refused the client (credentials, id), the host
  /// could not be resolved or the TLS handshake failed (libmosquitto then
  /// stops retrying); retrying will not help.
  enum Kind { kConnected, kDisconnected, kRefused } kind = kConnected;
  int code = 0;            ///< CONNACK or libmosquitto return code
  std::string text;        ///< readable reason
  uint64_t reconnects = 0; ///< MqttStats::reconnects at the event
};

/// A setup mistake the user must fix (unreadable TLS file, unresolvable
/// host, bad topic): retrying cannot help.
class MqttConfigError : public Error {
public:
  using Error::Error;
};

class MqttPublisher {
public:
  using EventFn = std::function<void(const MqttEvent &)>;

  /// Sets the client up and starts connecting; throws MqttConfigError.
  MqttPublisher(const MqttOptions &opt, EventFn on_event);
  /// Disconnects and joins both threads (no flush: call flush() first).
  ~MqttPublisher();
  MqttPublisher(const MqttPublisher &) = delete;
  MqttPublisher &operator=(const MqttPublisher &) = delete;

  /// Queues one message; takes only a short lock, never waits on the
  /// network. A full queue drops its oldest message.
  void enqueue(std::string topic, std::string payload, bool retain);
  /// Waits up to `timeout` for the queue to empty while connected; true
  /// when everything went out.
  bool flush(std::chrono::milliseconds timeout);
  MqttStats stats() const;

  /// Throws MqttConfigError unless `topic` is a valid topic to publish to.
  static void check_topic(const std::string &topic);

private:
  struct Message {
    std::string topic, payload;
    bool retain = false;
  };
  static void on_connect(mosquitto *, void *self, int rc);
  static void on_disconnect(mosquitto *, void *self, int rc);
  static void on_publish(mosquitto *, void *self, int mid);
  static void on_log(mosquitto *, void *self, int level, const char *text);
  void configure();
  void send_loop();
  bool can_send() const;

  MqttOptions opt_;
  EventFn on_event_;
  mosquitto *mosq_ = nullptr;
  std::thread sender_;

  mutable std::mutex mutex_; // guards everything below
  std::condition_variable cv_;
  std::deque<Message> queue_;
  int in_flight_ = 0; // handed to libmosquitto, not yet published
  bool connected_ = false, stopping_ = false, ever_connected_ = false;
  MqttStats stats_;
};

} // namespace poscom::gstelement
