// Shared helpers of the GStreamer tests: gst_init, a watchdog, the rendered
// default cell (rendered once per program), buffers from images, temp
// folders.
#pragma once

#include "test_env.h"

#include "poscom/render/scene.h"

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <string>
#include <unistd.h>

namespace poscom::test {

/// Resident memory tells nothing about leaks under AddressSanitizer: its
/// allocator keeps freed blocks in quarantine (256 MB) and never returns
/// them. There LeakSanitizer (at exit) and live_buffers() check for leaks
/// and the RSS limits are printed, not enforced; the release build
/// enforces them.
#ifdef POSCOM_TEST_ASAN
constexpr bool kRssMeansLeak = false;
#else
constexpr bool kRssMeansLeak = true;
#endif

/// Asks for GStreamer's leaks tracer, restricted to GstBuffer, so that
/// live_buffers() can count them. Call before gst_setup(); a GST_TRACERS
/// already set is left as it is.
inline void request_buffer_tracer() {
  g_setenv("GST_TRACERS", "leaks(GstBuffer)", FALSE);
}

/// A deadlock is a failure, not a hang: SIGALRM ends the program after
/// `seconds`. A hang guard, not a time limit under test: instrumented code
/// runs several times slower, so sanitizer builds get the same factor as
/// .ci/run's --timeout-multiplier.
struct Watchdog {
#ifdef POSCOM_TEST_ASAN
  static constexpr unsigned kHangFactor = 3;
#else
  static constexpr unsigned kHangFactor = 1;
#endif
  explicit Watchdog(unsigned seconds) { alarm(seconds * kHangFactor); }
  ~Watchdog() { alarm(0); }
  Watchdog(const Watchdog &) = delete;
  Watchdog &operator=(const Watchdog &) = delete;
};

inline void gst_setup() {
  static const bool once = [] {
    gst_init(nullptr, nullptr);
    return true;
  }();
  (void)once;
}

/// The default cell rendered in both views (noise as the renderer defaults).
struct RenderedPair {
  Scene scene;
  RenderedView left, right;
};

inline const RenderedPair &default_pair() {
  static const RenderedPair pair = [] {
    RenderedPair p;
    p.scene = make_default_cell();
    p.left = render_view(p.scene, 0);
    p.right = render_view(p.scene, 1);
    return p;
  }();
  return pair;
}

/// A fresh folder for one test's files: under the build tree when run by
/// meson (POSCOM_BUILD_DIR), else under the system temp folder, never in
/// the working directory (the benchmark and soak are run by hand too).
inline std::string temp_dir(const std::string &name) {
  const char *build = std::getenv("POSCOM_BUILD_DIR");
  const std::filesystem::path root =
      build && *build ? std::filesystem::path(build) / "tests" / "gst-tmp"
                      : std::filesystem::temp_directory_path() /
                            ("poscom-gst-" + std::to_string(getpid()));
  const std::filesystem::path d = root / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

/// The rig's true calibration written once per program.
inline const std::string &default_calibration() {
  static const std::string path = [] {
    const std::string p = temp_dir("calibration") + "/calib.yml";
    save_calibration(default_pair().scene, p);
    return p;
  }();
  return path;
}

/// Packed copy of a CV_8UC1 / CV_16UC1 image (GRAY8 / GRAY16_LE strides:
/// rows rounded up to 4 bytes, as GstVideoInfo computes them).
inline GstBuffer *buffer_from_mat(const cv::Mat &img, GstClockTime pts,
                                  GstClockTime duration = 100 * GST_MSECOND) {
  const size_t row = img.cols * img.elemSize();
  const size_t stride = GST_ROUND_UP_4(row);
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, stride * img.rows, nullptr);
  GstMapInfo map;
  gst_buffer_map(buf, &map, GST_MAP_WRITE);
  for (int y = 0; y < img.rows; ++y)
    memcpy(map.data + y * stride, img.ptr(y), row);
  gst_buffer_unmap(buf, &map);
  GST_BUFFER_PTS(buf) = pts;
  GST_BUFFER_DURATION(buf) = duration;
  return buf;
}

inline std::string gray_caps(int w, int h, const char *format = "GRAY8",
                             const char *fps = "10/1") {
  return std::string("video/x-raw,format=") + format +
         ",width=" + std::to_string(w) + ",height=" + std::to_string(h) +
         ",framerate=" + fps;
}

/// A target with recognisable numbers: vertex i of target k at
/// (100 k + 10 i + 0.25, 50 k + 5 i + 0.75).
inline GstPoscomTarget synthetic_target(int id, int k) {
  GstPoscomTarget t{};
  t.id = id;
  t.ratio = 0.1 + 0.01 * id;
  for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i) {
    t.vertices_px[i][0] = 100.0 * k + 10 * i + 0.25;
    t.vertices_px[i][1] = 50.0 * k + 5 * i + 0.75;
  }
  t.center_px[0] = 100.0 * k + 35.25;
  t.center_px[1] = 50.0 * k + 17.75;
  t.score = 0.9;
  return t;
}

/// GstBuffers alive now, as the leaks tracer counts them (every buffer of
/// every pipeline and pool of the process); -1 when the tracer is not on.
/// Call it only while no buffer flows: the tracer lists live objects
/// without a reference of its own and hands over "ownership" (GStreamer
/// 1.22 get-live-objects), so each is reffed here before the list is
/// freed, and a buffer freed meanwhile by another thread would be reffed
/// after its end.
inline long live_buffers() {
  long n = -1;
  GList *tracers = gst_tracing_get_active_tracers();
  for (GList *l = tracers; l; l = l->next) {
    if (strcmp(G_OBJECT_TYPE_NAME(l->data), "GstLeaksTracer") != 0)
      continue;
    GstStructure *info = nullptr;
    g_signal_emit_by_name(l->data, "get-live-objects", &info);
    if (!info)
      continue;
    const GValue *list = gst_structure_get_value(info, "live-objects-list");
    n = 0;
    for (guint i = 0; list && i < gst_value_list_get_size(list); ++i) {
      const GstStructure *o =
          gst_value_get_structure(gst_value_list_get_value(list, i));
      const GValue *obj = gst_structure_get_value(o, "object");
      if (!obj)
        continue;
      // Give back the reference the list is about to drop.
      if (G_VALUE_HOLDS_OBJECT(obj))
        g_object_ref(g_value_get_object(obj));
      else if (G_VALUE_HOLDS_BOXED(obj) && g_value_get_boxed(obj))
        gst_mini_object_ref(GST_MINI_OBJECT_CAST(g_value_get_boxed(obj)));
      if (G_VALUE_TYPE(obj) == GST_TYPE_BUFFER)
        ++n;
    }
    gst_structure_free(info);
  }
  g_list_free_full(tracers, gst_object_unref);
  return n;
}

/// First error message on the bus, or "".
inline std::string bus_error(GstBus *bus) {
  std::string text;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *err = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_error(m, &err, &dbg);
    if (text.empty())
      text = std::string(err->message) + " | " + (dbg ? dbg : "");
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
  }
  return text;
}

} // namespace poscom::test
