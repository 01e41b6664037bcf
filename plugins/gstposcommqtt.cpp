#include "gstposcommqtt.h"

#include <cerrno>
#include <cstring>
#include <mosquitto.h>

namespace poscom::gstelement {

namespace {

// libmosquitto's own limit of unacknowledged QoS 1/2 messages (and the
// broker's default receive maximum): beyond it libmosquitto queues without
// bound, so the sender keeps at most this many in its hands.
constexpr int kMaxInFlight = 20;

void init_library_once() {
  static const bool once = [] {
    mosquitto_lib_init();
    return true;
  }();
  (void)once;
}

std::string where(const MqttOptions &o) {
  return "MQTT broker " + o.host + ":" + std::to_string(o.port);
}

std::string error_text(int rc) {
  if (rc == MOSQ_ERR_ERRNO)
    return std::strerror(errno);
  return mosquitto_strerror(rc);
}

void check_file(const std::string &what, const std::string &path) {
  if (path.empty())
    return;
  if (FILE *f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
    return;
  }
  throw MqttConfigError(what + " '" + path + "': " + std::strerror(errno));
}

} // namespace

void MqttPublisher::check_topic(const std::string &topic) {
  if (topic.empty() ||
      mosquitto_pub_topic_check(topic.c_str()) != MOSQ_ERR_SUCCESS)
    throw MqttConfigError("MQTT topic '" + topic +
                          "' is not valid to publish to (no '+' or '#', not "
                          "empty)");
}

MqttPublisher::MqttPublisher(const MqttOptions &opt, EventFn on_event)
    : opt_(opt), on_event_(std::move(on_event)) {
  init_library_once();
  mosq_ = mosquitto_new(
      opt_.client_id.empty() ? nullptr : opt_.client_id.c_str(), true, this);
  if (!mosq_)
    throw MqttConfigError("cannot create an MQTT client: " +
                          std::string(std::strerror(errno)));
  try {
    configure();
  } catch (...) {
    mosquitto_destroy(mosq_);
    throw;
  }
  const int rc = mosquitto_connect_async(mosq_, opt_.host.c_str(), opt_.port,
                                         opt_.keepalive_s);
  const bool unresolved = rc == MOSQ_ERR_EAI || rc == MOSQ_ERR_INVAL;
  const std::string text =
      unresolved
          ? where(opt_) + ": cannot resolve the host (" + error_text(rc) + ")"
          : error_text(rc);
  if (unresolved && !opt_.retry_lookup) {
    mosquitto_destroy(mosq_);
    throw MqttConfigError(text);
  }
  // Any other failure (refused, unreachable) is the broker being down:
  // libmosquitto's thread keeps retrying.
  if (rc != MOSQ_ERR_SUCCESS && on_event_)
    on_event_({unresolved ? MqttEvent::kRefused : MqttEvent::kDisconnected, rc,
               text});
  const int lrc = mosquitto_loop_start(mosq_);
  if (lrc != MOSQ_ERR_SUCCESS) {
    mosquitto_destroy(mosq_);
    throw MqttConfigError("cannot start the MQTT thread: " + error_text(lrc));
  }
  sender_ = std::thread([this] { send_loop(); });
}

void MqttPublisher::configure() {
  mosquitto_connect_callback_set(mosq_, &MqttPublisher::on_connect);
  mosquitto_disconnect_callback_set(mosq_, &MqttPublisher::on_disconnect);
  mosquitto_publish_callback_set(mosq_, &MqttPublisher::on_publish);
  mosquitto_log_callback_set(mosq_, &MqttPublisher::on_log);
  mosquitto_reconnect_delay_set(mosq_, 1, unsigned(opt_.reconnect_delay_max_s),
                                true);
  mosquitto_max_inflight_messages_set(mosq_, kMaxInFlight);
  // One pose line per frame is a small write: without this, Nagle's
  // algorithm holds it for the broker's ACK (about 14 ms median through a
  // local broker, 2.7 ms with it).
  mosquitto_int_option(mosq_, MOSQ_OPT_TCP_NODELAY, 1);
  if (!opt_.username.empty() &&
      mosquitto_username_pw_set(
          mosq_, opt_.username.c_str(),
          opt_.password.empty() ? nullptr : opt_.password.c_str()) !=
          MOSQ_ERR_SUCCESS)
    throw MqttConfigError("MQTT username is not valid UTF-8");
  if (opt_.tls_ca_file.empty()) {
    if (!opt_.tls_cert_file.empty() || !opt_.tls_key_file.empty())
      throw MqttConfigError(
          "tls-cert-file and tls-key-file need tls-ca-file (the CA that "
          "signed the broker's certificate)");
    return;
  }
  check_file("tls-ca-file", opt_.tls_ca_file);
  check_file("tls-cert-file", opt_.tls_cert_file);
  check_file("tls-key-file", opt_.tls_key_file);
  if (opt_.tls_cert_file.empty() != opt_.tls_key_file.empty())
    throw MqttConfigError("tls-cert-file and tls-key-file go together");
  const auto opt_or_null = [](const std::string &s) {
    return s.empty() ? nullptr : s.c_str();
  };
  const int rc = mosquitto_tls_set(mosq_, opt_.tls_ca_file.c_str(), nullptr,
                                   opt_or_null(opt_.tls_cert_file),
                                   opt_or_null(opt_.tls_key_file), nullptr);
  if (rc != MOSQ_ERR_SUCCESS)
    throw MqttConfigError("TLS setup failed (" + error_text(rc) +
                          "): check tls-ca-file, tls-cert-file, tls-key-file");
}

MqttPublisher::~MqttPublisher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (sender_.joinable())
    sender_.join();
  mosquitto_disconnect(mosq_);
  mosquitto_loop_stop(mosq_, false);
  mosquitto_destroy(mosq_);
}

void MqttPublisher::enqueue(std::string topic, std::string payload,
                            bool retain) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.size() >= opt_.max_queue) {
      queue_.pop_front();
      ++stats_.dropped;
    }
    queue_.push_back({std::move(topic), std::move(payload), retain});
  }
  cv_.notify_all();
}

bool MqttPublisher::can_send() const {
  return connected_ && !queue_.empty() && in_flight_ < kMaxInFlight;
}

// The only thread that calls mosquitto_publish, so lines leave in order.
// In threaded mode mosquitto_publish only queues the packet and wakes
// libmosquitto's thread: it never waits on the socket.
void MqttPublisher::send_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stopping_ || can_send(); });
    if (stopping_)
      return;
    Message m = std::move(queue_.front());
    queue_.pop_front();
    ++in_flight_;
    lock.unlock();
    const int rc = mosquitto_publish(mosq_, nullptr, m.topic.c_str(),
                                     int(m.payload.size()), m.payload.data(),
                                     opt_.qos, m.retain);
    lock.lock();
    if (rc != MOSQ_ERR_SUCCESS) { // lost the connection just now
      --in_flight_;
      ++stats_.dropped;
    }
    cv_.notify_all();
  }
}

bool MqttPublisher::flush(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout, [this] {
    return !connected_ || (queue_.empty() && in_flight_ == 0);
  });
  return queue_.empty() && in_flight_ == 0;
}

MqttStats MqttPublisher::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  MqttStats s = stats_;
  s.queued = queue_.size() + uint64_t(in_flight_);
  s.connected = connected_;
  return s;
}

void MqttPublisher::on_connect(mosquitto *mosq, void *user, int rc) {
  auto *self = static_cast<MqttPublisher *>(user);
  MqttEvent ev{MqttEvent::kConnected, rc, mosquitto_connack_string(rc)};
  {
    std::lock_guard<std::mutex> lock(self->mutex_);
    if (rc == 0) {
      self->stats_.reconnects += self->ever_connected_ ? 1 : 0;
      self->ever_connected_ = self->connected_ = true;
    } else {
      ev.kind = MqttEvent::kRefused;
    }
    ev.reconnects = self->stats_.reconnects;
  }
  self->cv_.notify_all();
  if (rc != 0 && self->opt_.stop_on_refusal)
    mosquitto_disconnect(mosq); // ends libmosquitto's retry loop
  if (self->on_event_)
    self->on_event_(ev);
}

void MqttPublisher::on_disconnect(mosquitto *, void *user, int rc) {
  auto *self = static_cast<MqttPublisher *>(user);
  {
    std::lock_guard<std::mutex> lock(self->mutex_);
    self->connected_ = false;
    // QoS 0 packets not yet written are discarded by libmosquitto on
    // reconnect; QoS 1/2 ones are sent again and acknowledged later.
    if (self->opt_.qos == 0) {
      self->stats_.dropped += uint64_t(self->in_flight_);
      self->in_flight_ = 0;
    }
  }
  self->cv_.notify_all();
  if (self->on_event_)
    self->on_event_({MqttEvent::kDisconnected, rc,
                     rc == 0 ? "disconnected on request" : error_text(rc),
                     self->stats().reconnects});
}

void MqttPublisher::on_publish(mosquitto *, void *user, int) {
  auto *self = static_cast<MqttPublisher *>(user);
  {
    std::lock_guard<std::mutex> lock(self->mutex_);
    if (self->in_flight_ > 0)
      --self->in_flight_;
    ++self->stats_.published;
  }
  self->cv_.notify_all();
}

} // namespace poscom::gstelement

namespace poscom::gstelement {

// A failed TLS handshake ends libmosquitto's loop without a callback; its
// log line is the only sign of it.
void MqttPublisher::on_log(mosquitto *, void *user, int level,
                           const char *text) {
  auto *self = static_cast<MqttPublisher *>(user);
  if (level != MOSQ_LOG_ERR || !text || !self->on_event_)
    return;
  const std::string t = text;
  if (t.find("OpenSSL") != std::string::npos ||
      t.find("certificate") != std::string::npos)
    self->on_event_({MqttEvent::kRefused, MOSQ_ERR_TLS,
                     where(self->opt_) + ": TLS handshake failed (" + t +
                         "); check tls-ca-file, tls-cert-file, tls-key-file"});
}

} // namespace poscom::gstelement
