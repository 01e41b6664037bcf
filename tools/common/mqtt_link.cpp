#include "mqtt_link.h"

#include <cerrno>
#include <cstring>
#include <mosquitto.h>

namespace poscom {

namespace {

// The broker's CONNACK on localhost takes under 1 ms; across a plant
// network tens of ms.
constexpr std::chrono::seconds kConnackWait{5};

std::string broker(const MqttLinkOptions &o) {
  return o.host + ":" + std::to_string(o.port);
}

} // namespace

MqttLink::MqttLink(MqttLinkOptions opts, std::vector<std::string> subscriptions)
    : opts_(std::move(opts)), subscriptions_(std::move(subscriptions)) {
  mosquitto_lib_init();
  const bool clean = opts_.client_id.empty();
  mosq_ = mosquitto_new(clean ? nullptr : opts_.client_id.c_str(), clean, this);
  if (!mosq_)
    throw Error("MQTT: cannot create a client");
  if (!opts_.username.empty())
    mosquitto_username_pw_set(mosq_, opts_.username.c_str(),
                              opts_.password.empty() ? nullptr
                                                     : opts_.password.c_str());
  if (!opts_.tls_ca_file.empty() &&
      mosquitto_tls_set(mosq_, opts_.tls_ca_file.c_str(), nullptr, nullptr,
                        nullptr, nullptr) != MOSQ_ERR_SUCCESS) {
    mosquitto_destroy(mosq_);
    mosq_ = nullptr;
    throw Error("MQTT: --tls-ca " + opts_.tls_ca_file + ": cannot be used");
  }
  mosquitto_connect_callback_set(mosq_, &MqttLink::on_connect);
  mosquitto_disconnect_callback_set(mosq_, &MqttLink::on_disconnect);
  mosquitto_subscribe_callback_set(mosq_, &MqttLink::on_subscribe);
  mosquitto_message_callback_set(mosq_, &MqttLink::on_message);
  mosquitto_publish_callback_set(mosq_, &MqttLink::on_publish);
  mosquitto_reconnect_delay_set(mosq_, 1, 10, true);
  // Lines are small and each one is due now: Nagle's algorithm held them
  // back (median 13.7 ms of the 10-rig load test's latency was waiting).
  mosquitto_int_option(mosq_, MOSQ_OPT_TCP_NODELAY, 1);
  const int rc = mosquitto_connect(mosq_, opts_.host.c_str(), opts_.port,
                                   opts_.keepalive_s);
  if (rc != MOSQ_ERR_SUCCESS) {
    const std::string why =
        rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc);
    mosquitto_destroy(mosq_);
    mosq_ = nullptr;
    throw Error("MQTT: cannot reach the broker at " + broker(opts_) + ": " +
                why + " (is mosquitto running? --host, --port)");
  }
  mosquitto_loop_start(mosq_);
  wait_for_connack();
}

void MqttLink::wait_for_connack() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, kConnackWait,
               [this] { return connections_ > 0 || !refusal_.empty(); });
  if (refusal_.empty())
    return; // connected, or still trying: libmosquitto goes on
  const std::string why = refusal_;
  lock.unlock();
  mosquitto_disconnect(mosq_);
  mosquitto_loop_stop(mosq_, true);
  mosquitto_destroy(mosq_);
  mosq_ = nullptr;
  throw Error("MQTT: " + why);
}

MqttLink::~MqttLink() {
  if (!mosq_)
    return;
  mosquitto_disconnect(mosq_);
  mosquitto_loop_stop(mosq_, false);
  mosquitto_destroy(mosq_);
}

void MqttLink::on_connect(mosquitto *m, void *self_, int rc) {
  auto *self = static_cast<MqttLink *>(self_);
  std::lock_guard<std::mutex> lock(self->mutex_);
  if (rc != 0) {
    self->refusal_ =
        "broker " + broker(self->opts_) +
        " refused the connection: " + mosquitto_connack_string(rc) +
        " (--username, --password, --client-id)";
    self->cv_.notify_all();
    return;
  }
  self->cv_.notify_all();
  if (self->connections_++ > 0)
    self->events_.push_back("reconnected to " + broker(self->opts_));
  for (const std::string &s : self->subscriptions_)
    mosquitto_subscribe(m, nullptr, s.c_str(), self->opts_.qos);
}

void MqttLink::on_disconnect(mosquitto *, void *self_, int rc) {
  auto *self = static_cast<MqttLink *>(self_);
  if (rc == 0)
    return; // our own disconnect
  std::lock_guard<std::mutex> lock(self->mutex_);
  self->events_.push_back("lost the broker " + broker(self->opts_) +
                          "; reconnecting");
}

void MqttLink::on_subscribe(mosquitto *, void *self_, int, int count,
                            const int *granted_qos) {
  auto *self = static_cast<MqttLink *>(self_);
  std::lock_guard<std::mutex> lock(self->mutex_);
  std::string topics;
  for (const std::string &s : self->subscriptions_)
    topics += (topics.empty() ? "" : ", ") + s;
  // 0x80: the broker refused the subscription (its ACL).
  const bool refused = count < 1 || granted_qos[0] == 0x80;
  self->events_.push_back((refused ? "the broker refused the subscription "
                                     "to "
                                   : "subscribed to ") +
                          topics + " on " + broker(self->opts_));
}

void MqttLink::on_message(mosquitto *, void *self_,
                          const mosquitto_message *m) {
  auto *self = static_cast<MqttLink *>(self_);
  MqttMessage msg{
      m->topic,
      std::string(static_cast<const char *>(m->payload), size_t(m->payloadlen)),
      std::chrono::steady_clock::now()};
  std::lock_guard<std::mutex> lock(self->mutex_);
  self->inbox_.push_back(std::move(msg));
  ++self->received_;
  self->cv_.notify_one();
}

void MqttLink::on_publish(mosquitto *, void *self_, int) {
  auto *self = static_cast<MqttLink *>(self_);
  std::lock_guard<std::mutex> lock(self->mutex_);
  ++self->delivered_;
  self->cv_.notify_all();
}

std::vector<MqttMessage> MqttLink::take(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout,
               [this] { return !inbox_.empty() || !refusal_.empty(); });
  std::vector<MqttMessage> out(std::make_move_iterator(inbox_.begin()),
                               std::make_move_iterator(inbox_.end()));
  inbox_.clear();
  return out;
}

bool MqttLink::publish(const std::string &topic, const std::string &payload,
                       bool retain) {
  {
    // Counted first: the callback may run before mosquitto_publish returns.
    std::lock_guard<std::mutex> lock(mutex_);
    ++published_;
  }
  if (mosquitto_publish(mosq_, nullptr, topic.c_str(), int(payload.size()),
                        payload.data(), opts_.qos, retain) == MOSQ_ERR_SUCCESS)
    return true;
  std::lock_guard<std::mutex> lock(mutex_);
  --published_;
  return false;
}

bool MqttLink::drain(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout,
                      [this] { return delivered_ >= published_; });
}

std::string MqttLink::refusal() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refusal_;
}

std::vector<std::string> MqttLink::take_events() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

uint64_t MqttLink::received() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_;
}

uint64_t MqttLink::reconnects() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return connections_ > 0 ? connections_ - 1 : 0;
}

} // namespace poscom
