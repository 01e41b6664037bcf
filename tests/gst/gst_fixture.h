// Shared helpers of the GStreamer tests: gst_init, the rendered default
// cell (rendered once per program), buffers from images, temp folders.
#pragma once

#include "test_env.h"

#include "poscom/render/scene.h"

#include <cstring>
#include <filesystem>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <string>

namespace poscom::test {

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

/// A fresh folder under the build tree for one test's files.
inline std::string temp_dir(const std::string &name) {
  const std::filesystem::path d =
      std::filesystem::path(build_dir()) / "tests" / "gst-tmp" / name;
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
