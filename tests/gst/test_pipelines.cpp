// Whole pipelines: the issue's exact gst-launch line on a rendered sequence
// (poses equal the library's on the same frames), every script of
// pipelines/ parsed, and those that need no camera run.
#include "gst_fixture.h"

#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"
#include "poscom/stereo/locator.h"

#include <cstdio>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <vector>

using namespace poscom::test;
using nlohmann::json;

namespace {

// Milliseconds since 1970 of "YYYY-MM-DDTHH:MM:SS.mmmZ".
double utc_ms(const json &v) {
  std::tm tm{};
  int ms = 0;
  std::sscanf(v.get<std::string>().c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3d",
              &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min,
              &tm.tm_sec, &ms);
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return double(timegm(&tm)) * 1000 + ms;
}

constexpr int kFrames = 3;

std::string script(const std::string &name) {
  return source_dir() + "/pipelines/" + name;
}

/// Run argv in cwd with BUILD_DIR set; returns exit status, stdout in *out.
int run(const std::vector<std::string> &argv, const std::string &cwd,
        std::string *out = nullptr,
        const std::vector<std::string> &env_add = {}) {
  std::vector<gchar *> args;
  for (const auto &a : argv)
    args.push_back(const_cast<gchar *>(a.c_str()));
  args.push_back(nullptr);
  gchar **env = g_get_environ();
  env = g_environ_setenv(env, "BUILD_DIR", build_dir().c_str(), TRUE);
  for (const auto &kv : env_add) {
    const auto eq = kv.find('=');
    env = g_environ_setenv(env, kv.substr(0, eq).c_str(),
                           kv.substr(eq + 1).c_str(), TRUE);
  }
  gchar *sout = nullptr, *serr = nullptr;
  gint status = -1;
  GError *err = nullptr;
  const gboolean ok =
      g_spawn_sync(cwd.c_str(), args.data(), env, G_SPAWN_SEARCH_PATH, nullptr,
                   nullptr, &sout, &serr, &status, &err);
  g_strfreev(env);
  if (!ok) {
    ADD_FAILURE() << argv[0] << ": " << err->message;
    g_error_free(err);
    return -1;
  }
  if (out)
    *out = sout ? sout : "";
  if (status != 0)
    std::fprintf(stderr, "%s failed:\n%s\n%s\n", argv[0].c_str(), sout, serr);
  g_free(sout);
  g_free(serr);
  return g_spawn_check_wait_status(status, nullptr) ? 0 : 1;
}

/// A rendered sequence of kFrames frames (poscom-render), once per program.
const std::string &sequence() {
  static const std::string dir = [] {
    const std::string d = temp_dir("sequence");
    EXPECT_EQ(run({build_dir() + "/tools/poscom-render", "--out", d, "--frames",
                   std::to_string(kFrames)},
                  d),
              0);
    return d;
  }();
  return dir;
}

std::vector<json> read_lines(const std::string &path) {
  std::ifstream in(path);
  std::vector<json> out;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty())
      out.push_back(json::parse(line));
  return out;
}

} // namespace

// The issue's line, verbatim, run where the rendered files are.
TEST(Pipelines, IssueLineEqualsLibrary) {
  gst_setup();
  const std::string dir = sequence();
  const std::string line =
      "multifilesrc location=left_%04d.png caps=image/png,framerate=10/1 ! "
      "pngdec ! videoconvert ! video/x-raw,format=GRAY8 ! poscomdetect response=fixed ! "
      "s.sink_0 multifilesrc location=right_%04d.png "
      "caps=image/png,framerate=10/1 ! pngdec ! videoconvert ! "
      "video/x-raw,format=GRAY8 ! poscomdetect response=fixed ! s.sink_1 poscomstereo name=s "
      "! poscomlocate calibration=calib.yml ! poscomjson ! filesink "
      "location=poses.jsonl";
  std::vector<std::string> argv = {"gst-launch-1.0", "-q"};
  gchar **words = g_strsplit(line.c_str(), " ", -1);
  for (gchar **w = words; *w; ++w)
    argv.push_back(*w);
  g_strfreev(words);
  ASSERT_EQ(run(argv, dir), 0);
  const auto poses = read_lines(dir + "/poses.jsonl");
  ASSERT_EQ(poses.size(), size_t(kFrames));
  const poscom::Detector det(poscom::Catalog::thesis_default());
  const poscom::Locator loc(poscom::load_stereo_calibration(dir + "/calib.yml"),
                            poscom::Catalog::thesis_default());
  const json truth = json::parse(std::ifstream(dir + "/truth.json"));
  double sum_sq = 0, worst_lib = 0;
  int n = 0;
  for (int f = 0; f < kFrames; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "/left_%04d.png", f);
    const cv::Mat l = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    std::snprintf(name, sizeof name, "/right_%04d.png", f);
    const cv::Mat r = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    const poscom::FramePoses lib = loc.locate(det.detect(l), det.detect(r));
    const json &p = poses[f];
    EXPECT_EQ(p["schema_version"], 1);
    EXPECT_EQ(p["frame"], f);
    EXPECT_EQ(p["pts_ns"], int64_t(f) * 100000000);
    EXPECT_TRUE(p["source"].is_null());
    // From the pipeline clock: wall-clock time, 100 ms of pts apart. The
    // first frame passes while the pipeline prerolls, before it has a
    // clock and a base time: null then.
    if (f == 0) {
      EXPECT_TRUE(p["capture_utc"].is_null() || p["capture_utc"].is_string());
    } else {
      ASSERT_TRUE(p["capture_utc"].is_string()) << "frame " << f;
      EXPECT_EQ(p["capture_utc"].get<std::string>().size(), 24u);
    }
    if (f > 1) {
      EXPECT_NEAR(utc_ms(p["capture_utc"]) -
                      utc_ms(poses[f - 1]["capture_utc"]),
                  100, 1);
    }
    ASSERT_EQ(p["targets"].size(), lib.targets.size());
    ASSERT_GE(lib.targets.size(), 5u);
    for (size_t k = 0; k < lib.targets.size(); ++k) {
      const json &t = p["targets"][k];
      EXPECT_EQ(t["id"], lib.targets[k].id);
      for (int i = 0; i < 3; ++i) {
        const double d =
            t["position_mm"][i].get<double>() - lib.targets[k].position_mm()(i);
        EXPECT_LE(std::abs(d), 0.5e-4 + 1e-9); // JSON keeps 4 decimals
        worst_lib = std::max(worst_lib, std::abs(d));
      }
      for (const json &tt : truth["frames"][f]["targets"]) {
        if (tt["id"] != t["id"])
          continue;
        double e2 = 0;
        for (int i = 0; i < 3; ++i)
          e2 += std::pow(t["position_mm"][i].get<double>() -
                             tt["center_world_mm"][i].get<double>(),
                         2);
        EXPECT_LT(std::sqrt(e2), 1.0) << "frame " << f << " id " << t["id"];
        sum_sq += e2;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 0);
  std::printf("[ figures  ] issue line: %d poses over %d frames, RMS position "
              "error vs truth %.4f mm, largest difference from the library "
              "%.2g mm\n",
              n, kFrames, std::sqrt(sum_sq / n), worst_lib);
}

TEST(Pipelines, EveryScriptParses) {
  gst_setup();
  const std::string dir = sequence();
  const std::string calib = dir + "/calib.yml";
  const std::vector<std::vector<std::string>> scripts = {
      {script("demo.sh"), "--print", dir + "/demo"},
      {script("live.sh"), "--print", "/dev/video0", "/dev/video1", calib,
       dir + "/live.webm"},
      {script("from-files.sh"), "--print", dir + "/l.mkv", dir + "/r.mkv",
       calib, dir},
      {script("stream.sh"), "--print", dir},
  };
  for (const auto &argv : scripts) {
    std::string desc;
    ASSERT_EQ(run(argv, dir, &desc), 0) << argv[0];
    GError *err = nullptr;
    GstElement *p = gst_parse_launch(desc.c_str(), &err);
    EXPECT_EQ(err, nullptr)
        << argv[0] << ": " << (err ? err->message : "") << "\n"
        << desc;
    if (err)
      g_error_free(err);
    if (p)
      gst_object_unref(p);
  }
}

TEST(Pipelines, DemoRuns) {
  const std::string out = temp_dir("demo");
  std::string text;
  ASSERT_EQ(run({script("demo.sh"), out}, out, &text, {"FRAMES=3"}), 0);
  EXPECT_NE(text.find("RMS position error"), std::string::npos) << text;
  EXPECT_EQ(read_lines(out + "/poses.jsonl").size(), 3u);
  std::ifstream webm(out + "/annotated.webm", std::ios::binary | std::ios::ate);
  EXPECT_GT(int64_t(webm.tellg()), 10000);
  const auto at = text.find("RMS position error");
  std::printf("[ figures  ] demo (3 frames): %s\n",
              text.substr(text.rfind('\n', at) + 1).c_str());
}

// Recorded views (lossless Matroska of the rendered frames) through
// from-files.sh.
TEST(Pipelines, FromFilesRuns) {
  const std::string dir = sequence();
  for (const char *view : {"left", "right"}) {
    const std::string rec =
        "multifilesrc location=" + dir + "/" + view +
        "_%04d.png stop-index=" + std::to_string(kFrames - 1) +
        " caps=image/png,framerate=10/1 ! pngdec ! videoconvert ! "
        "video/x-raw,format=GRAY8 ! matroskamux ! filesink location=" +
        dir + "/" + view + ".mkv";
    std::vector<std::string> argv = {"gst-launch-1.0", "-q"};
    gchar **words = g_strsplit(rec.c_str(), " ", -1);
    for (gchar **w = words; *w; ++w)
      argv.push_back(*w);
    g_strfreev(words);
    ASSERT_EQ(run(argv, dir), 0);
  }
  const std::string out = temp_dir("from-files");
  ASSERT_EQ(run({script("from-files.sh"), dir + "/left.mkv", dir + "/right.mkv",
                 dir + "/calib.yml", out},
                out),
            0);
  const auto poses = read_lines(out + "/poses.jsonl");
  ASSERT_EQ(poses.size(), size_t(kFrames));
  EXPECT_GE(poses[0]["targets"].size(), 5u);
}

// RTP/VP8 to a UDP port on 127.0.0.1 (received here) and poses from a TCP
// server on 127.0.0.1, bounded by FRAMES.
TEST(Pipelines, StreamRuns) {
  gst_setup();
  const std::string dir = sequence();
  const int rtp_port = 25000 + (g_random_int() % 2000) * 2;
  const std::string rx_desc =
      "udpsrc port=" + std::to_string(rtp_port) +
      " caps=application/x-rtp,media=video,encoding-name=VP8,payload=96,"
      "clock-rate=90000 ! rtpvp8depay ! fakesink name=sink signal-handoffs=1";
  GstElement *rx = gst_parse_launch(rx_desc.c_str(), nullptr);
  ASSERT_NE(rx, nullptr);
  GstElement *sink = gst_bin_get_by_name(GST_BIN(rx), "sink");
  int frames = 0;
  g_signal_connect(sink, "handoff",
                   G_CALLBACK(+[](GstElement *, GstBuffer *, GstPad *,
                                  gpointer n) { ++*static_cast<int *>(n); }),
                   &frames);
  ASSERT_NE(gst_element_set_state(rx, GST_STATE_PLAYING),
            GST_STATE_CHANGE_FAILURE);
  EXPECT_EQ(run({script("stream.sh"), dir, "127.0.0.1",
                 std::to_string(rtp_port), std::to_string(rtp_port + 1)},
                dir, nullptr, {"FRAMES=3"}),
            0);
  for (int i = 0; i < 100 && frames < kFrames; ++i)
    g_usleep(20000);
  gst_element_set_state(rx, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(rx);
  EXPECT_EQ(frames, kFrames) << "VP8 frames received over RTP";
}
