// A real MQTT broker (mosquitto) on a free localhost port, started and
// stopped by the test, and a libmosquitto subscriber that records what it
// receives. Shared by test_publish and bench_publish.
#pragma once

#include <arpa/inet.h>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <fstream>
#include <glib.h>
#include <mosquitto.h>
#include <mutex>
#include <netinet/in.h>
#include <stdexcept>
#include <string>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <utility>
#include <vector>

namespace poscom::test {

/// A TCP port nobody listens on now (the kernel's pick for port 0).
inline int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  bind(fd, reinterpret_cast<sockaddr *>(&a), sizeof a);
  getsockname(fd, reinterpret_cast<sockaddr *>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

inline bool port_open(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(uint16_t(port));
  const bool ok = connect(fd, reinterpret_cast<sockaddr *>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

/// Path of a program, from PATH or the sbin folders (mosquitto lives in
/// /usr/sbin, which a user's PATH may lack); "" when absent.
inline std::string find_program(const char *name) {
  if (gchar *p = g_find_program_in_path(name)) {
    std::string s = p;
    g_free(p);
    return s;
  }
  for (const char *dir : {"/usr/sbin/", "/usr/local/sbin/"}) {
    const std::string p = std::string(dir) + name;
    if (access(p.c_str(), X_OK) == 0)
      return p;
  }
  return "";
}

/// mosquitto on 127.0.0.1:port with a config written into `dir`
/// (anonymous access unless `extra_config` says otherwise, no persistence).
class Broker {
public:
  Broker(const std::string &dir, int port, const std::string &extra_config = "")
      : port_(port), conf_(dir + "/mosquitto.conf") {
    std::ofstream(conf_) << "listener " << port << " 127.0.0.1\n"
                         << "persistence false\nlog_dest none\n"
                         << "set_tcp_nodelay true\n"
                         << (extra_config.empty() ? "allow_anonymous true\n"
                                                  : extra_config);
    start();
  }
  ~Broker() { kill(); }
  Broker(const Broker &) = delete;
  Broker &operator=(const Broker &) = delete;

  void start() {
    const std::string exe = find_program("mosquitto");
    if (exe.empty())
      throw std::runtime_error("mosquitto not installed (.ci/setup installs "
                               "it)");
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL); // no orphan if the test dies
      execl(exe.c_str(), exe.c_str(), "-c", conf_.c_str(),
            static_cast<char *>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 300 && !port_open(port_); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!port_open(port_))
      throw std::runtime_error("mosquitto did not start on port " +
                               std::to_string(port_));
  }
  /// SIGKILL: the broker vanishes as in a crash (no clean disconnect).
  void kill() {
    if (pid_ <= 0)
      return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  int port() const { return port_; }

private:
  int port_;
  std::string conf_;
  pid_t pid_ = -1;
};

/// Subscribes (QoS 1) to `pattern` on every (re)connection and keeps every
/// message received, in order.
class Subscriber {
public:
  Subscriber(int port, const std::string &pattern) : pattern_(pattern) {
    mosquitto_lib_init();
    mosq_ = mosquitto_new(nullptr, true, this);
    mosquitto_connect_callback_set(mosq_, [](mosquitto *m, void *u, int rc) {
      auto *self = static_cast<Subscriber *>(u);
      if (rc == 0)
        mosquitto_subscribe(m, nullptr, self->pattern_.c_str(), 1);
    });
    mosquitto_subscribe_callback_set(
        mosq_, [](mosquitto *, void *u, int, int, const int *) {
          auto *self = static_cast<Subscriber *>(u);
          std::lock_guard<std::mutex> lock(self->mutex_);
          self->subscribed_ = true;
          self->cv_.notify_all();
        });
    mosquitto_message_callback_set(
        mosq_, [](mosquitto *, void *u, const mosquitto_message *m) {
          auto *self = static_cast<Subscriber *>(u);
          std::lock_guard<std::mutex> lock(self->mutex_);
          self->messages_.emplace_back(
              m->topic, std::string(static_cast<const char *>(m->payload),
                                    size_t(m->payloadlen)));
          self->arrivals_utc_ns_.push_back(
              std::chrono::duration_cast<std::chrono::nanoseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count());
          self->cv_.notify_all();
        });
    mosquitto_reconnect_delay_set(mosq_, 1, 1, false);
    mosquitto_int_option(mosq_, MOSQ_OPT_TCP_NODELAY, 1);
    mosquitto_connect(mosq_, "127.0.0.1", port, 30);
    mosquitto_loop_start(mosq_);
  }
  ~Subscriber() {
    mosquitto_disconnect(mosq_);
    mosquitto_loop_stop(mosq_, false);
    mosquitto_destroy(mosq_);
  }
  bool wait_subscribed(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [this] { return subscribed_; });
  }
  /// Waits until `n` messages on `topic` ("" = any) arrived.
  size_t wait_count(const std::string &topic, size_t n,
                    std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return count_locked(topic) >= n; });
    return count_locked(topic);
  }
  std::vector<std::pair<std::string, std::string>> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }

  /// When each message of messages() arrived (system clock, ns).
  std::vector<int64_t> arrivals_utc_ns() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return arrivals_utc_ns_;
  }

private:
  size_t count_locked(const std::string &topic) const {
    size_t n = 0;
    for (const auto &m : messages_)
      n += topic.empty() || m.first == topic;
    return n;
  }
  std::string pattern_;
  mosquitto *mosq_ = nullptr;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool subscribed_ = false;
  std::vector<std::pair<std::string, std::string>> messages_;
  std::vector<int64_t> arrivals_utc_ns_;
};

/// A libmosquitto publisher (QoS 1 by default) for tests that play a rig.
class Publisher {
public:
  explicit Publisher(int port, int qos = 1) : qos_(qos) {
    mosquitto_lib_init();
    mosq_ = mosquitto_new(nullptr, true, this);
    mosquitto_max_inflight_messages_set(mosq_, 0); // no cap: a burst of rigs
    mosquitto_int_option(mosq_, MOSQ_OPT_TCP_NODELAY, 1);
    mosquitto_connect_callback_set(mosq_, [](mosquitto *, void *u, int rc) {
      auto *self = static_cast<Publisher *>(u);
      std::lock_guard<std::mutex> lock(self->mutex_);
      self->connected_ = rc == 0;
      self->cv_.notify_all();
    });
    if (mosquitto_connect(mosq_, "127.0.0.1", port, 30) != MOSQ_ERR_SUCCESS)
      throw std::runtime_error("publisher: cannot connect to port " +
                               std::to_string(port));
    mosquitto_loop_start(mosq_);
    // Connected before the first line, so that a test's first line is
    // not queued behind the connection.
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, std::chrono::seconds(5),
                      [this] { return connected_; }))
      throw std::runtime_error("publisher: no CONNACK from port " +
                               std::to_string(port));
  }
  ~Publisher() {
    mosquitto_disconnect(mosq_);
    mosquitto_loop_stop(mosq_, false);
    mosquitto_destroy(mosq_);
  }
  Publisher(const Publisher &) = delete;
  Publisher &operator=(const Publisher &) = delete;
  bool publish(const std::string &topic, const std::string &payload) {
    return mosquitto_publish(mosq_, nullptr, topic.c_str(), int(payload.size()),
                             payload.data(), qos_, false) == MOSQ_ERR_SUCCESS;
  }

private:
  int qos_;
  mosquitto *mosq_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool connected_ = false;
};

} // namespace poscom::test
