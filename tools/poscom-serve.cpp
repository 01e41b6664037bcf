// poscom-serve: the live chain in one process, its annotated video served
// over RTSP (rtsp://HOST:PORT/<rig>) and its poses published to MQTT
// (poscompublish). The chain runs whether or not anyone watches; each RTSP
// client's encoder is fed from the chain's last frames (appsink -> appsrc),
// so a slow or vanished viewer never holds up the poses.
#include "cli_args.h"
#include "poscom/core/error.h"
#include "poscom/core/json_lines.h"

#include <climits>
#include <csignal>
#include <cstdio>
#include <glib-unix.h>
#include <gst/gst.h>
#include <gst/rtsp-server/rtsp-server.h>
#include <iostream>
#include <mutex>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-serve", "[options] LAUNCH",
    "Runs LAUNCH, a gst-launch-1.0 description of the live chain whose "
    "output carries the poses (it ends after poscomlocate), then "
    "poscompublish (poses to MQTT), poscomoverlay and an RTSP server, and "
    "serves the annotated video at rtsp://ADDRESS:PORT/RIG.",
    "poscom-serve --rig cell3 --mqtt-host broker.local \\\n"
    "  --calibration seq/calib.yml \"$(cat chain.txt)\"\n"
    "with chain.txt holding the live chain up to poscomlocate, e.g.\n"
    "  multifilesrc location=seq/left_%04d.png loop=true\n"
    "    caps=image/png,framerate=10/1 ! pngdec ! poscomdetect ! queue !\n"
    "    s.sink_0 multifilesrc location=seq/right_%04d.png loop=true\n"
    "    caps=image/png,framerate=10/1 ! pngdec ! poscomdetect view=right !\n"
    "    queue ! s.sink_1 poscomstereo name=s ! queue !\n"
    "    poscomlocate calibration=seq/calib.yml\n"
    "then watch with\n"
    "  gst-launch-1.0 rtspsrc location=rtsp://HOST:8554/cell3 ! decodebin !\n"
    "    autovideosink\n"
    "and read the poses with\n"
    "  mosquitto_sub -h broker.local -t 'poscom/cell3/#'",
    "0 end of stream, --duration reached or Ctrl-C; 1 the chain failed (bad "
    "LAUNCH, an element error, a refused MQTT setup, the port in use); 2 a "
    "usage error."};

struct Options {
  std::string launch, rig = "rig1", address = "0.0.0.0", codec = "jpeg";
  int port = 8554;
  std::string calibration;
  bool mqtt = true;
  std::string mqtt_host = "localhost";
  int mqtt_port = 1883, qos = 1, max_queue = 100;
  std::string username, password, tls_ca, tls_cert, tls_key;
  int duration_s = 0;
};

// gst_parse_launch's quoting: double quotes, with \ before " and \.
std::string quoted(const std::string &s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      out += '\\';
    out += c;
  }
  return out + "\"";
}

// `name=value` for a string property when set (quoted for gst_parse_launch).
std::string prop(const char *name, const std::string &value) {
  if (value.empty())
    return "";
  return std::string(" ") + name + "=" + quoted(value);
}

std::string publish_element(const Options &o) {
  if (!o.mqtt)
    return "";
  return " ! poscompublish name=publish" + prop("host", o.mqtt_host) +
         " port=" + std::to_string(o.mqtt_port) + prop("rig", o.rig) +
         " qos=" + std::to_string(o.qos) +
         " max-queue=" + std::to_string(o.max_queue) +
         prop("username", o.username) + prop("password", o.password) +
         prop("tls-ca-file", o.tls_ca) + prop("tls-cert-file", o.tls_cert) +
         prop("tls-key-file", o.tls_key);
}

// The chain, then MQTT, the overlay, and the frames for the RTSP clients.
std::string chain_description(const Options &o) {
  return o.launch + publish_element(o) +
         " ! videoconvert ! video/x-raw,format=BGRx ! poscomoverlay" +
         prop("calibration", o.calibration) +
         " ! videoconvert ! video/x-raw,format=I420"
         " ! appsink name=video sync=true max-buffers=2 drop=true "
         "emit-signals=true";
}

// What each RTSP client's pipeline does with the frames.
std::string media_description(const Options &o) {
  const std::string enc =
      o.codec == "vp8"
          ? "vp8enc deadline=1 cpu-used=8 ! rtpvp8pay name=pay0 pt=96"
          : "jpegenc ! rtpjpegpay name=pay0 pt=26";
  // At most 2 frames wait for a slow encoder; the oldest go first.
  return "( appsrc name=frames is-live=true format=time do-timestamp=true "
         "max-bytes=0 max-buffers=2 leaky-type=downstream ! " +
         enc + " )";
}

std::vector<Option> options(Options &o) {
  return {
      {"--rig", "NAME",
       "rig name: RTSP path /NAME, MQTT topics poscom/NAME/poses and "
       "poscom/NAME/targets/<id>, and the \"rig\" of the pose lines when "
       "the chain's poscomlocate names none; letters, digits, '-', '_', '.' "
       "(default: rig1)",
       [&](ArgReader &r) {
         o.rig = r.value();
         if (const std::string why = rig_name_problem(o.rig); !why.empty())
           throw UsageError("--rig: " + why);
       }},
      {"--port", "N", "RTSP TCP port, 1-65535 (default: 8554)",
       [&](ArgReader &r) { o.port = r.integer(1, 65535); }},
      {"--address", "ADDR",
       "address the RTSP server listens on (default: 0.0.0.0)",
       [&](ArgReader &r) { o.address = r.value(); }},
      {"--codec", "jpeg|vp8", "RTP/JPEG or RTP/VP8 (default: jpeg)",
       [&](ArgReader &r) {
         o.codec = r.value();
         if (o.codec != "jpeg" && o.codec != "vp8")
           throw UsageError("--codec: '" + o.codec + "' is not jpeg or vp8");
       }},
      {"--calibration", "FILE",
       "stereo calibration for the overlay's 3D axes (default: none, axes "
       "from the detections)",
       [&](ArgReader &r) { o.calibration = r.value(); }},
      {"--mqtt-host", "HOST", "MQTT broker (default: localhost)",
       [&](ArgReader &r) { o.mqtt_host = r.value(); }},
      {"--mqtt-port", "N", "MQTT broker TCP port, 1-65535 (default: 1883)",
       [&](ArgReader &r) { o.mqtt_port = r.integer(1, 65535); }},
      {"--qos", "N", "MQTT quality of service 0, 1 or 2 (default: 1)",
       [&](ArgReader &r) { o.qos = r.integer(0, 2); }},
      {"--username", "NAME", "MQTT user name (default: anonymous)",
       [&](ArgReader &r) { o.username = r.value(); }},
      {"--password", "TEXT", "MQTT password (default: none)",
       [&](ArgReader &r) { o.password = r.value(); }},
      {"--tls-ca-file", "FILE",
       "CA of the broker's certificate, PEM; when set, MQTT uses TLS "
       "(default: none)",
       [&](ArgReader &r) { o.tls_ca = r.value(); }},
      {"--tls-cert-file", "FILE",
       "client certificate, PEM, with --tls-key-file (default: none)",
       [&](ArgReader &r) { o.tls_cert = r.value(); }},
      {"--tls-key-file", "FILE", "client private key, PEM (default: none)",
       [&](ArgReader &r) { o.tls_key = r.value(); }},
      {"--max-queue", "N",
       "MQTT messages kept while the broker is slow or gone, oldest dropped "
       "first, 1-1000000 (default: 100)",
       [&](ArgReader &r) { o.max_queue = r.integer(1, 1000000); }},
      {"--no-mqtt", "", "serve the video only (default: publish to MQTT)",
       [&](ArgReader &) { o.mqtt = false; }},
      {"--duration", "S",
       "stop after S seconds; 0 = at end of stream or Ctrl-C (default: 0)",
       [&](ArgReader &r) { o.duration_s = r.integer(0, INT_MAX); }},
  };
}

// false after --help.
bool parse(int argc, char **argv, Options &o) {
  if (!parse_command_line(argc, argv, kInfo, options(o),
                          [&](const std::string &arg) {
                            if (!o.launch.empty())
                              throw UsageError(arg + ": one LAUNCH "
                                                     "description only "
                                                     "(quote it)");
                            o.launch = arg;
                          }))
    return false;
  if (o.launch.empty())
    throw UsageError("missing LAUNCH, the description of the live chain");
  return true;
}

// ---- the frames: appsink of the chain -> appsrc of each RTSP client ------

class FrameFanout {
public:
  void add(GstElement *appsrc) {
    std::lock_guard<std::mutex> lock(mutex_);
    sources_.push_back(GST_ELEMENT(gst_object_ref(appsrc)));
  }
  void remove(GstElement *appsrc) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = sources_.begin(); it != sources_.end(); ++it)
      if (*it == appsrc) {
        gst_object_unref(*it);
        sources_.erase(it);
        return;
      }
  }
  // Streaming thread of the chain: never waits on a client (each appsrc
  // keeps 2 frames and drops the oldest).
  void push(GstSample *sample) {
    GstBuffer *buf = gst_sample_get_buffer(sample);
    GstCaps *caps = gst_sample_get_caps(sample);
    std::lock_guard<std::mutex> lock(mutex_);
    for (GstElement *src : sources_) {
      g_object_set(src, "caps", caps, nullptr);
      GstBuffer *copy = gst_buffer_copy(buf);
      // The client's pipeline stamps its own running time (do-timestamp).
      GST_BUFFER_PTS(copy) = GST_BUFFER_DTS(copy) = GST_CLOCK_TIME_NONE;
      GstFlowReturn ret = GST_FLOW_OK;
      g_signal_emit_by_name(src, "push-buffer", copy, &ret);
      gst_buffer_unref(copy);
    }
  }
  ~FrameFanout() {
    for (GstElement *s : sources_)
      gst_object_unref(s);
  }

private:
  std::mutex mutex_;
  std::vector<GstElement *> sources_;
};

GstFlowReturn on_new_sample(GstElement *sink, gpointer user) {
  GstSample *sample = nullptr;
  g_signal_emit_by_name(sink, "pull-sample", &sample);
  if (!sample)
    return GST_FLOW_EOS;
  static_cast<FrameFanout *>(user)->push(sample);
  gst_sample_unref(sample);
  return GST_FLOW_OK;
}

void on_media_unprepared(GstRTSPMedia *, gpointer appsrc) {
  // The fanout is reached through the appsrc's data.
  auto *fanout = static_cast<FrameFanout *>(
      g_object_get_data(G_OBJECT(appsrc), "poscom-fanout"));
  fanout->remove(GST_ELEMENT(appsrc));
}

void on_media_configure(GstRTSPMediaFactory *, GstRTSPMedia *media,
                        gpointer user) {
  GstElement *bin = gst_rtsp_media_get_element(media);
  GstElement *src = gst_bin_get_by_name_recurse_up(GST_BIN(bin), "frames");
  g_object_set_data(G_OBJECT(src), "poscom-fanout", user);
  g_signal_connect_object(media, "unprepared", G_CALLBACK(on_media_unprepared),
                          src, GConnectFlags(0));
  static_cast<FrameFanout *>(user)->add(src);
  gst_object_unref(src);
  gst_object_unref(bin);
}

// ---- the main loop --------------------------------------------------------

struct Run {
  GMainLoop *loop = nullptr;
  int exit_code = 0;
};

void report_element_message(GstMessage *m) {
  const GstStructure *s = gst_message_get_structure(m);
  const char *name = gst_structure_get_name(s);
  if (g_str_has_prefix(name, "poscompublish-")) {
    gchar *text = gst_structure_to_string(s);
    std::fprintf(stderr, "poscom-serve: %s\n", text);
    g_free(text);
  }
}

gboolean on_bus(GstBus *, GstMessage *m, gpointer user) {
  auto *run = static_cast<Run *>(user);
  GError *err = nullptr;
  gchar *dbg = nullptr;
  switch (GST_MESSAGE_TYPE(m)) {
  case GST_MESSAGE_ERROR:
    gst_message_parse_error(m, &err, &dbg);
    std::fprintf(stderr, "poscom-serve: %s: %s\n  (%s)\n",
                 GST_OBJECT_NAME(GST_MESSAGE_SRC(m)), err->message,
                 dbg ? dbg : "");
    run->exit_code = kExitFailure;
    g_main_loop_quit(run->loop);
    break;
  case GST_MESSAGE_WARNING:
    gst_message_parse_warning(m, &err, &dbg);
    std::fprintf(stderr, "poscom-serve: warning: %s: %s\n",
                 GST_OBJECT_NAME(GST_MESSAGE_SRC(m)), err->message);
    break;
  case GST_MESSAGE_EOS:
    g_main_loop_quit(run->loop);
    break;
  case GST_MESSAGE_ELEMENT:
    report_element_message(m);
    break;
  default:
    break;
  }
  if (err)
    g_error_free(err);
  g_free(dbg);
  return TRUE;
}

gboolean quit_loop(gpointer user) {
  g_main_loop_quit(static_cast<Run *>(user)->loop);
  return G_SOURCE_REMOVE;
}

// The chain's poscomlocate elements that name no rig take --rig, so the
// lines carry the rig their topics and RTSP path say.
void name_the_rig(GstElement *pipeline, const std::string &rig) {
  GstIterator *it = gst_bin_iterate_recurse(GST_BIN(pipeline));
  GValue item = G_VALUE_INIT;
  while (gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
    GstElement *e = GST_ELEMENT(g_value_get_object(&item));
    GstElementFactory *f = gst_element_get_factory(e);
    if (f && g_strcmp0(GST_OBJECT_NAME(f), "poscomlocate") == 0) {
      gchar *named = nullptr;
      g_object_get(e, "rig", &named, nullptr);
      if (!named)
        g_object_set(e, "rig", rig.c_str(), nullptr);
      g_free(named);
    }
    g_value_reset(&item);
  }
  g_value_unset(&item);
  gst_iterator_free(it);
}

GstElement *launch_chain(const Options &o) {
  const std::string desc = chain_description(o);
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  if (err) {
    const std::string text = err->message;
    g_error_free(err);
    if (p)
      gst_object_unref(p);
    throw Error("LAUNCH: " + text + "\n  (the chain was: " + desc + ")");
  }
  name_the_rig(p, o.rig);
  return p;
}

GstRTSPServer *start_server(const Options &o, FrameFanout &fanout) {
  GstRTSPServer *server = gst_rtsp_server_new();
  gst_rtsp_server_set_address(server, o.address.c_str());
  gst_rtsp_server_set_service(server, std::to_string(o.port).c_str());
  GstRTSPMediaFactory *factory = gst_rtsp_media_factory_new();
  gst_rtsp_media_factory_set_launch(factory, media_description(o).c_str());
  // One encoder for all clients of the path.
  gst_rtsp_media_factory_set_shared(factory, TRUE);
  g_signal_connect(factory, "media-configure", G_CALLBACK(on_media_configure),
                   &fanout);
  GstRTSPMountPoints *mounts = gst_rtsp_server_get_mount_points(server);
  gst_rtsp_mount_points_add_factory(mounts, ("/" + o.rig).c_str(), factory);
  g_object_unref(mounts);
  if (gst_rtsp_server_attach(server, nullptr) == 0) {
    g_object_unref(server);
    throw Error("--port " + std::to_string(o.port) + ": cannot listen on " +
                o.address + ":" + std::to_string(o.port) +
                " (in use, or not an address of this machine)");
  }
  return server;
}

int serve(const Options &o) {
  GstElement *chain = launch_chain(o);
  FrameFanout fanout;
  GstElement *sink = gst_bin_get_by_name(GST_BIN(chain), "video");
  g_signal_connect(sink, "new-sample", G_CALLBACK(on_new_sample), &fanout);
  gst_object_unref(sink);
  Run run;
  run.loop = g_main_loop_new(nullptr, FALSE);
  GstBus *bus = gst_element_get_bus(chain);
  gst_bus_add_watch(bus, on_bus, &run);
  GstRTSPServer *server = nullptr;
  try {
    server = start_server(o, fanout);
  } catch (...) {
    gst_bus_remove_watch(bus);
    gst_object_unref(bus);
    gst_object_unref(chain);
    g_main_loop_unref(run.loop);
    throw;
  }
  g_unix_signal_add(SIGINT, quit_loop, &run);
  g_unix_signal_add(SIGTERM, quit_loop, &run);
  if (o.duration_s > 0)
    g_timeout_add_seconds(guint(o.duration_s), quit_loop, &run);
  std::fprintf(stderr, "poscom-serve: serving rtsp://%s:%d/%s\n",
               o.address.c_str(), o.port, o.rig.c_str());
  if (gst_element_set_state(chain, GST_STATE_PLAYING) ==
      GST_STATE_CHANGE_FAILURE) {
    run.exit_code = kExitFailure; // the bus says why, before the idle quit
    g_idle_add(quit_loop, &run);
  }
  g_main_loop_run(run.loop);
  gst_element_set_state(chain, GST_STATE_NULL);
  gst_bus_remove_watch(bus);
  gst_object_unref(bus);
  gst_object_unref(chain);
  g_object_unref(server);
  g_main_loop_unref(run.loop);
  return run.exit_code;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-serve", [&] {
    Options o;
    if (!parse(argc, argv, o))
      return 0;
    gst_init(nullptr, nullptr);
    return serve(o);
  });
}
