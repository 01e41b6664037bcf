// poscompublish against a real mosquitto broker on a free localhost port:
// every frame's line arrives at QoS 1, a broker crash does not stall the
// video and the element reconnects, setup mistakes say what is wrong.
#include "appsrc_chain.h"
#include "mqtt_fixture.h"

#include <algorithm>
#include <atomic>
#include <climits>
#include <fcntl.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sys/prctl.h>

using namespace poscom::test;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

/// Element messages, warnings and errors of a pipeline, as they are posted.
class BusLog {
public:
  explicit BusLog(GstElement *pipeline) : bus_(gst_element_get_bus(pipeline)) {
    gst_bus_set_sync_handler(bus_, &BusLog::handle, this, nullptr);
  }
  ~BusLog() {
    gst_bus_set_sync_handler(bus_, nullptr, nullptr, nullptr);
    gst_object_unref(bus_);
  }
  /// Element messages (their structure as text), "warning: TEXT" and
  /// "error: TEXT".
  std::vector<std::string> entries() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_;
  }
  bool has_prefix(const std::string &prefix) const {
    for (const auto &e : entries())
      if (e.rfind(prefix, 0) == 0)
        return true;
    return false;
  }
  std::string first(const std::string &prefix) const {
    for (const auto &e : entries())
      if (e.rfind(prefix, 0) == 0)
        return e;
    return "";
  }

private:
  static GstBusSyncReply handle(GstBus *, GstMessage *m, gpointer user) {
    auto *self = static_cast<BusLog *>(user);
    std::string entry;
    GError *err = nullptr;
    gchar *dbg = nullptr;
    switch (GST_MESSAGE_TYPE(m)) {
    case GST_MESSAGE_ELEMENT: {
      gchar *text = gst_structure_to_string(gst_message_get_structure(m));
      entry = text;
      g_free(text);
      break;
    }
    case GST_MESSAGE_WARNING:
      gst_message_parse_warning(m, &err, &dbg);
      entry = std::string("warning: ") + err->message;
      break;
    case GST_MESSAGE_ERROR:
      gst_message_parse_error(m, &err, &dbg);
      entry = std::string("error: ") + err->message;
      break;
    default:
      return GST_BUS_PASS;
    }
    if (err)
      g_error_free(err);
    g_free(dbg);
    std::lock_guard<std::mutex> lock(self->mutex_);
    self->entries_.push_back(entry);
    return GST_BUS_PASS;
  }
  GstBus *bus_;
  mutable std::mutex mutex_;
  std::vector<std::string> entries_;
};

guint64 counter(GstElement *pipeline, const char *name) {
  GstElement *pub = gst_bin_get_by_name(GST_BIN(pipeline), "pub");
  guint64 v = 0;
  g_object_get(pub, name, &v, nullptr);
  gst_object_unref(pub);
  return v;
}

// Waits until the element has nothing queued or in flight.
bool wait_drained(GstElement *pipeline, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (counter(pipeline, "queued") > 0 && Clock::now() < end)
    std::this_thread::sleep_for(20ms);
  return counter(pipeline, "queued") == 0;
}

std::string publish_tail(int port, const std::string &extra) {
  return "! poscompublish name=pub host=127.0.0.1 port=" +
         std::to_string(port) + " rig=testrig " + extra +
         " ! fakesink name=sink";
}

int frame_of(const std::string &line) {
  return nlohmann::json::parse(line).at("frame").get<int>();
}

} // namespace

class Publish : public ::testing::Test {
protected:
  void SetUp() override { gst_setup(); }
};

// Every frame's line reaches a QoS 1 subscriber, in order, with its targets;
// the last pose of each target is retained for later subscribers.
TEST_F(Publish, EveryFrameArrivesAtQos1AndTargetsAreRetained) {
  const std::string dir = temp_dir("publish-every-frame");
  Broker broker(dir, free_port());
  Subscriber sub(broker.port(), "poscom/testrig/#");
  ASSERT_TRUE(sub.wait_subscribed(3s));
  const int n = 40;
  GstElement *p = gst_parse_launch(
      appsrc_chain("rig=testrig " +
                   publish_tail(broker.port(), "qos=1 max-queue=1000"))
          .c_str(),
      nullptr);
  ASSERT_NE(p, nullptr);
  BusLog log(p);
  push_pairs(p, n, 10 * GST_MSECOND);
  ASSERT_EQ(run_to_eos(p), "");
  ASSERT_TRUE(wait_drained(p, 5s));
  EXPECT_EQ(sub.wait_count("poscom/testrig/poses", n, 5s), size_t(n));
  EXPECT_EQ(counter(p, "dropped"), 0u);
  EXPECT_EQ(counter(p, "reconnects"), 0u);
  EXPECT_TRUE(log.has_prefix("poscompublish-connected"));
  EXPECT_FALSE(log.has_prefix("warning: ")) << log.first("warning: ");

  // The frame lines in order, each with the cell's targets.
  std::vector<int> frames;
  std::set<std::string> target_topics;
  size_t n_targets = 0;
  for (const auto &[topic, payload] : sub.messages()) {
    EXPECT_EQ(nlohmann::json::parse(payload).at("rig"), "testrig") << topic;
    if (topic == "poscom/testrig/poses") {
      frames.push_back(frame_of(payload));
      n_targets = nlohmann::json::parse(payload).at("targets").size();
    } else {
      target_topics.insert(topic);
    }
  }
  ASSERT_EQ(frames.size(), size_t(n));
  for (int i = 0; i < n; ++i)
    EXPECT_EQ(frames[i], i);
  ASSERT_GE(n_targets, 2u);
  EXPECT_EQ(target_topics.size(), n_targets);
  EXPECT_EQ(counter(p, "published"), n * (1 + n_targets));
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);

  // A subscriber arriving later gets each target's last pose at once.
  Subscriber late(broker.port(), "poscom/testrig/targets/#");
  ASSERT_EQ(late.wait_count("", n_targets, 3s), n_targets);
  for (const auto &[topic, payload] : late.messages()) {
    const auto j = nlohmann::json::parse(payload);
    EXPECT_EQ(j.at("frame").get<int>(), n - 1) << topic;
    ASSERT_EQ(j.at("targets").size(), 1u);
    EXPECT_EQ(topic, "poscom/testrig/targets/" +
                         std::to_string(j["targets"][0].at("id").get<int>()));
  }

  // Poses of another rig under these topics: one warning naming both,
  // however many frames.
  p = gst_parse_launch(
      appsrc_chain("rig=north " + publish_tail(broker.port(), "")).c_str(),
      nullptr);
  ASSERT_NE(p, nullptr);
  {
    BusLog other(p);
    push_pairs(p, 5, 10 * GST_MSECOND);
    ASSERT_EQ(run_to_eos(p), "");
    int warnings = 0;
    for (const auto &e : other.entries())
      warnings += e.rfind("warning: ", 0) == 0;
    EXPECT_EQ(warnings, 1);
    EXPECT_EQ(other.first("warning: "),
              "warning: Poses of rig 'north' published under the topics of "
              "rig 'testrig'");
  }
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);
}

// The broker crashes for 3 s while the video runs at 20 fps: the video
// keeps its pace, lines beyond max-queue are dropped and counted, the
// element reconnects and the subscriber gets the frames after the restart.
TEST_F(Publish, BrokerCrashNeverStallsTheVideo) {
#ifdef POSCOM_TEST_ASAN
  // Real time: the instrumented chain runs at ~5 frames/s (140 frames took
  // 28.7 s), below this test's 20 fps, so the frame-rate figure would
  // measure the sanitizer. The release stage runs it.
  GTEST_SKIP() << "real-time test, run by the release build";
#endif
  const std::string dir = temp_dir("publish-broker-crash");
  Broker broker(dir, free_port());
  Subscriber sub(broker.port(), "poscom/testrig/poses");
  ASSERT_TRUE(sub.wait_subscribed(3s));
  const int n = 140; // 7 s at 20 fps
  const GstClockTime period = 50 * GST_MSECOND;
  GstElement *p = gst_parse_launch(
      appsrc_chain(publish_tail(broker.port(), "qos=1 max-queue=5 "
                                               "reconnect-delay-max=1 "
                                               "retain-targets=false"),
                   "20/1")
          .c_str(),
      nullptr);
  ASSERT_NE(p, nullptr);
  BusLog log(p);
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "sink");
  g_object_set(sink, "sync", TRUE, nullptr);
  std::vector<Clock::time_point> arrivals;
  std::mutex arrivals_mutex;
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  auto probe = [](GstPad *, GstPadProbeInfo *, gpointer user) {
    auto *v = static_cast<
        std::pair<std::vector<Clock::time_point> *, std::mutex *> *>(user);
    std::lock_guard<std::mutex> lock(*v->second);
    v->first->push_back(Clock::now());
    return GST_PAD_PROBE_OK;
  };
  std::pair<std::vector<Clock::time_point> *, std::mutex *> probe_data{
      &arrivals, &arrivals_mutex};
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, probe, &probe_data,
                    nullptr);
  gst_object_unref(pad);
  push_pairs(p, n, period);

  // The crash from this thread: a broker forked by a thread that ends
  // would die with it (PR_SET_PDEATHSIG).
  gst_element_set_state(p, GST_STATE_PLAYING);
  std::this_thread::sleep_for(1500ms);
  broker.kill();
  std::this_thread::sleep_for(3s);
  broker.start();
  const std::string err = run_to_eos(p);
  ASSERT_EQ(err, "");
  ASSERT_TRUE(wait_drained(p, 5s));

  // The pace: sync=true at 20 fps, so the buffers reach the sink every
  // 50 ms (longest gap measured: 210 ms on the shared 2-core machine); a
  // wait on the broker would show as a gap of 1 s (the reconnect delay) or
  // 3 s (the outage).
  ASSERT_EQ(arrivals.size(), size_t(n));
  double max_gap_ms = 0;
  for (size_t i = 1; i < arrivals.size(); ++i)
    max_gap_ms = std::max(max_gap_ms, std::chrono::duration<double, std::milli>(
                                          arrivals[i] - arrivals[i - 1])
                                          .count());
  const double span_s =
      std::chrono::duration<double>(arrivals.back() - arrivals.front()).count();
  std::printf("crash test: %d frames in %.2f s (nominal %.2f), longest gap "
              "%.0f ms; published %lu, dropped %lu, reconnects %lu\n",
              n, span_s, (n - 1) * 0.05, max_gap_ms,
              (unsigned long)counter(p, "published"),
              (unsigned long)counter(p, "dropped"),
              (unsigned long)counter(p, "reconnects"));
  EXPECT_LT(max_gap_ms, 500.0);
  EXPECT_NEAR(span_s, (n - 1) * 0.05, 0.5);

  EXPECT_GE(counter(p, "reconnects"), 1u);
  // 3 s of 20 lines/s with room for 5: most of the outage is dropped.
  EXPECT_GE(counter(p, "dropped"), 30u);
  EXPECT_EQ(counter(p, "published") + counter(p, "dropped"), guint64(n));
  EXPECT_TRUE(log.has_prefix("poscompublish-disconnected"));
  const auto entries = log.entries();
  EXPECT_GE(std::count_if(entries.begin(), entries.end(),
                          [](const std::string &e) {
                            return e.rfind("poscompublish-connected", 0) == 0;
                          }),
            2);
  // The subscriber reconnects too and sees the last frames.
  sub.wait_count("poscom/testrig/poses", 1, 3s);
  int last = -1;
  for (const auto &m : sub.messages())
    last = std::max(last, frame_of(m.second));
  EXPECT_EQ(last, n - 1);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(p);
}

// An unresolvable host stops the pipeline with an error naming the host;
// with on-config-error=warning the video runs and a warning says so.
TEST_F(Publish, UnresolvableHostIsAnErrorOrAWarning) {
  const std::string tail = "! poscompublish name=pub host=no-such-host.invalid "
                           "port=1883 ";
  {
    GstElement *p =
        gst_parse_launch(appsrc_chain(tail + "! fakesink").c_str(), nullptr);
    BusLog log(p);
    EXPECT_EQ(gst_element_set_state(p, GST_STATE_PAUSED),
              GST_STATE_CHANGE_FAILURE);
    const std::string e = log.first("error: ");
    EXPECT_NE(e.find("no-such-host.invalid"), std::string::npos) << e;
    EXPECT_NE(e.find("cannot resolve"), std::string::npos) << e;
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
  }
  {
    GstElement *p = gst_parse_launch(
        appsrc_chain(tail + "on-config-error=warning flush-timeout=0 "
                            "retain-targets=false ! fakesink")
            .c_str(),
        nullptr);
    BusLog log(p);
    push_pairs(p, 5, 10 * GST_MSECOND);
    EXPECT_EQ(run_to_eos(p), "");
    const std::string w = log.first("warning: ");
    EXPECT_NE(w.find("cannot resolve"), std::string::npos) << w;
    EXPECT_FALSE(log.has_prefix("error: "));
    EXPECT_EQ(counter(p, "published"), 0u);
    EXPECT_EQ(counter(p, "queued"), 5u);
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
  }
}

// A broker that wants a password: the wrong one is an error that names
// the refusal; the right one connects and publishes.
TEST_F(Publish, RefusedCredentialsAreAnError) {
  const std::string dir = temp_dir("publish-credentials");
  const std::string pw = dir + "/passwords";
  const std::string cmd = find_program("mosquitto_passwd") + " -b -c " + pw +
                          " cell secret > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  Broker broker(dir, free_port(),
                "allow_anonymous false\npassword_file " + pw + "\n");
  for (const char *password : {"wrong", "secret"}) {
    GstElement *p = gst_parse_launch(
        appsrc_chain(publish_tail(broker.port(), std::string("max-queue=1000 "
                                                             "username=cell "
                                                             "password=") +
                                                     password))
            .c_str(),
        nullptr);
    BusLog log(p);
    push_pairs(p, 200, 10 * GST_MSECOND);
    const std::string err = run_to_eos(p);
    if (std::string(password) == "wrong") {
      // The refusal may come after the last frame: wait for it.
      for (int i = 0; i < 300 && !log.has_prefix("error: "); ++i)
        std::this_thread::sleep_for(10ms);
      const std::string e = log.first("error: ");
      EXPECT_NE(e.find("refused"), std::string::npos) << e << " | " << err;
      EXPECT_NE(e.find("not authorised"), std::string::npos) << e;
    } else {
      EXPECT_EQ(err, "");
      ASSERT_TRUE(wait_drained(p, 5s));
      EXPECT_GT(counter(p, "published"), 200u);
    }
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
  }
}

// ---- poscom-serve ---------------------------------------------------------

namespace {

std::string serve_exe() {
  return std::string(std::getenv("POSCOM_BUILD_DIR")) + "/tools/poscom-serve";
}

/// poscom-serve as a child process (stderr to `log`), stopped with SIGTERM.
class ServeProcess {
public:
  ServeProcess(const std::vector<std::string> &args, const std::string &log) {
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL); // no orphan if the test dies
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 2);
      std::vector<char *> argv;
      const std::string exe = serve_exe();
      argv.push_back(const_cast<char *>(exe.c_str()));
      for (const auto &a : args)
        argv.push_back(const_cast<char *>(a.c_str()));
      argv.push_back(nullptr);
      execv(exe.c_str(), argv.data());
      _exit(127);
    }
  }
  /// SIGTERM, then the exit code (-1: killed by a signal).
  int stop() {
    if (pid_ <= 0)
      return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  ~ServeProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

private:
  pid_t pid_ = -1;
};

int exit_code(const std::string &cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Pixels clearly not gray: the overlay's colours on the gray render.
int coloured_pixels(const GstMapInfo &map, int w, int h) {
  int n = 0;
  for (int i = 0; i < w * h; ++i) {
    const guint8 *p = map.data + 4 * i;
    const int lo = std::min({p[0], p[1], p[2]}),
              hi = std::max({p[0], p[1], p[2]});
    n += hi - lo > 60;
  }
  return n;
}

} // namespace

TEST(Serve, HelpAndUsageErrors) {
  const std::string exe = serve_exe();
  const std::string dir = temp_dir("serve-usage");
  EXPECT_EQ(exit_code(exe + " --help > " + dir + "/help.txt"), 0);
  std::ifstream in(dir + "/help.txt");
  const std::string help((std::istreambuf_iterator<char>(in)), {});
  for (const char *opt : {"--rig", "--port", "--mqtt-host", "--mqtt-port",
                          "--qos", "--codec", "--duration", "Exit codes"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  EXPECT_EQ(exit_code(exe + " --bogus x 2> /dev/null"), 2);
  EXPECT_EQ(exit_code(exe + " --port 0 x 2> /dev/null"), 2);
  EXPECT_EQ(exit_code(exe + " 2> /dev/null"), 2); // no LAUNCH
  EXPECT_EQ(exit_code(exe + " 'nosuchelement ! fakesink' 2> /dev/null"), 1);
}

// poscom-serve runs the chain on a looped rendered pair: an rtspsrc client
// on localhost decodes annotated side-by-side frames while the poses of the
// same process arrive at the broker.
TEST(Serve, RtspClientGetsAnnotatedFramesWhilePosesGoToMqtt) {
  gst_setup();
  const std::string dir = temp_dir("serve-rtsp");
  const auto &pair = default_pair();
  cv::imwrite(dir + "/left.png", pair.left.image);
  cv::imwrite(dir + "/right.png", pair.right.image);
  Broker broker(dir, free_port());
  Subscriber sub(broker.port(), "poscom/servetest/poses");
  ASSERT_TRUE(sub.wait_subscribed(3s));
  const int rtsp_port = free_port();
  const std::string src = " caps=image/png,framerate=10/1 ! pngdec ! ";
  const std::string launch =
      "multifilesrc location=" + dir + "/left.png" + src +
      "poscomdetect ! queue ! s.sink_0 multifilesrc location=" + dir +
      "/right.png" + src +
      "poscomdetect view=right ! queue ! s.sink_1 poscomstereo name=s "
      "mode=side-by-side ! poscomlocate calibration=" +
      default_calibration();
  ServeProcess serve({"--rig", "servetest", "--port", std::to_string(rtsp_port),
                      "--address", "127.0.0.1", "--mqtt-host", "127.0.0.1",
                      "--mqtt-port", std::to_string(broker.port()),
                      "--calibration", default_calibration(), "--duration",
                      "60", launch},
                     dir + "/serve.log");
  for (int i = 0; i < 500 && !port_open(rtsp_port); ++i)
    std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(port_open(rtsp_port)) << "see " << dir << "/serve.log";

  const std::string client =
      "rtspsrc location=rtsp://127.0.0.1:" + std::to_string(rtsp_port) +
      "/servetest protocols=tcp latency=0 ! rtpjpegdepay ! jpegdec ! "
      "videoconvert ! video/x-raw,format=BGRx ! appsink name=out sync=false";
  GstElement *p = gst_parse_launch(client.c_str(), nullptr);
  ASSERT_NE(p, nullptr);
  GstElement *out = gst_bin_get_by_name(GST_BIN(p), "out");
  gst_element_set_state(p, GST_STATE_PLAYING);
  int frames = 0, min_coloured = INT_MAX, w = 0, h = 0;
  for (int i = 0; i < 5; ++i) {
    GstSample *s = nullptr;
    g_signal_emit_by_name(out, "try-pull-sample", 10 * GST_SECOND, &s);
    if (!s)
      break;
    GstVideoInfo info;
    gst_video_info_from_caps(&info, gst_sample_get_caps(s));
    w = GST_VIDEO_INFO_WIDTH(&info);
    h = GST_VIDEO_INFO_HEIGHT(&info);
    GstMapInfo map;
    gst_buffer_map(gst_sample_get_buffer(s), &map, GST_MAP_READ);
    min_coloured = std::min(min_coloured, coloured_pixels(map, w, h));
    gst_buffer_unmap(gst_sample_get_buffer(s), &map);
    gst_sample_unref(s);
    ++frames;
  }
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(out);
  gst_object_unref(p);
  const size_t lines = sub.wait_count("poscom/servetest/poses", 5, 5s);
  EXPECT_EQ(serve.stop(), 0);
  std::printf("rtsp: %d frames %dx%d, fewest coloured pixels %d; %zu pose "
              "lines\n",
              frames, w, h, min_coloured, lines);
  ASSERT_EQ(frames, 5) << "see " << dir << "/serve.log";
  EXPECT_EQ(w, 2 * pair.left.image.cols);
  EXPECT_EQ(h, pair.left.image.rows);
  // The render is gray: colour comes only from the overlay.
  EXPECT_GT(min_coloured, 1000);
  EXPECT_GE(lines, 5u);
  // The chain's poscomlocate names no rig: it takes --rig.
  for (const auto &m : sub.messages()) {
    const auto j = nlohmann::json::parse(m.second);
    EXPECT_GE(j.at("targets").size(), 2u);
    EXPECT_EQ(j.at("rig"), "servetest");
  }
}

// TLS: a broker with a certificate from a CA made here; tls-ca-file set,
// the element connects and every line is acknowledged. An unreadable TLS
// file is an error that names it.
TEST_F(Publish, TlsWithTheBrokersCa) {
  const std::string dir = temp_dir("publish-tls");
  const std::string openssl = find_program("openssl");
  ASSERT_FALSE(openssl.empty()) << "openssl not installed";
  std::ofstream(dir + "/san.ext") << "subjectAltName=IP:127.0.0.1\n";
  const std::string key = " -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 "
                          "-nodes -days 1";
  const std::string cmd =
      "cd " + dir + " && " + openssl + " req -x509" + key +
      " -keyout ca.key -out ca.crt -subj /CN=poscom-test-ca && " + openssl +
      " req" + key + " -keyout server.key -out server.csr -subj /CN=127.0.0.1" +
      " && " + openssl +
      " x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial "
      "-days 1 -extfile san.ext -out server.crt && chmod 644 server.key && " +
      openssl + " req -x509" + key +
      " -keyout other.key -out other.crt -subj /CN=another-ca";
  // (mosquitto started as root reads its files as user mosquitto)
  ASSERT_EQ(std::system((cmd + " > openssl.log 2>&1").c_str()), 0) << cmd;
  Broker broker(dir, free_port(),
                "allow_anonymous true\ncafile " + dir + "/ca.crt\ncertfile " +
                    dir + "/server.crt\nkeyfile " + dir + "/server.key\n");
  GstElement *p = gst_parse_launch(
      appsrc_chain(publish_tail(broker.port(), "retain-targets=false "
                                               "tls-ca-file=" +
                                                   dir + "/ca.crt"))
          .c_str(),
      nullptr);
  BusLog log(p);
  push_pairs(p, 10, 10 * GST_MSECOND);
  EXPECT_EQ(run_to_eos(p), "");
  ASSERT_TRUE(wait_drained(p, 5s));
  EXPECT_EQ(counter(p, "published"), 10u);
  EXPECT_TRUE(log.has_prefix("poscompublish-connected"));
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);

  // A CA that did not sign the broker's certificate: the handshake fails.
  GstElement *untrusted = gst_parse_launch(
      appsrc_chain(
          publish_tail(broker.port(), "tls-ca-file=" + dir + "/other.crt"))
          .c_str(),
      nullptr);
  BusLog untrusted_log(untrusted);
  push_pairs(untrusted, 10, 10 * GST_MSECOND);
  const std::string untrusted_err = run_to_eos(untrusted);
  for (int i = 0; i < 300 && !untrusted_log.has_prefix("error: "); ++i)
    std::this_thread::sleep_for(10ms);
  const std::string te = untrusted_log.first("error: ");
  std::printf("untrusted CA: %s\n", te.c_str());
  EXPECT_NE(te.find("TLS handshake failed"), std::string::npos)
      << te << " | " << untrusted_err;
  gst_element_set_state(untrusted, GST_STATE_NULL);
  gst_object_unref(untrusted);

  GstElement *bad = gst_parse_launch(
      appsrc_chain(
          publish_tail(broker.port(), "tls-ca-file=" + dir + "/no-such-ca.crt"))
          .c_str(),
      nullptr);
  BusLog bad_log(bad);
  EXPECT_EQ(gst_element_set_state(bad, GST_STATE_PAUSED),
            GST_STATE_CHANGE_FAILURE);
  const std::string e = bad_log.first("error: ");
  EXPECT_NE(e.find("no-such-ca.crt"), std::string::npos) << e;
  gst_element_set_state(bad, GST_STATE_NULL);
  gst_object_unref(bad);
}
