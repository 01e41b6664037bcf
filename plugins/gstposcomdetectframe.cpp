#include "gstposcomdetectframe.h"

#include "gstposcomcommon.h"

#include <algorithm>
#include <cmath>
#include <gst/video/gstvideometa.h>

namespace poscom::gstelement {

// Limited-range 8-bit luma (16 = black, 235 = white, as a camera's YUV
// output and videoconvert's I420 give it): the response's levels, given in
// full-range DN, moved onto that scale, so the ratios are those of full
// range without converting a pixel.
poscom::CameraResponse limited_range_response(poscom::CameraResponse r) {
  const double white = r.white_level_dn > 0 ? r.white_level_dn : 255.0;
  r.black_level_dn = 16.0 + r.black_level_dn * 219.0 / 255.0;
  r.white_level_dn = 16.0 + white * 219.0 / 255.0;
  return r;
}

// The "detection" parameters GStreamer analytics readers (DL Streamer's
// gvametaconvert, gvawatermark) take from a region of interest.
static GstStructure *detection_params(const GstPoscomTarget &t,
                                      GstPoscomView view) {
  gchar *label = g_strdup_printf("poscom-%d", t.id);
  GstStructure *s = gst_structure_new(
      "detection", "label", G_TYPE_STRING, label, "label_id", G_TYPE_INT, t.id,
      "confidence", G_TYPE_DOUBLE, t.score, "view", G_TYPE_STRING,
      view == GST_POSCOM_VIEW_RIGHT ? "right" : "left", nullptr);
  g_free(label);
  return s;
}

// One region of interest per target: id = target id, a "detection"
// structure (label poscom-<id>, confidence = score, normalised box) and the
// full "poscom-target" structure.
void attach_roi_metas(GstBuffer *buf,
                      const std::vector<GstPoscomTarget> &targets,
                      GstPoscomView view, int width, int height) {
  for (const GstPoscomTarget &t : targets) {
    double x0 = t.vertices_px[0][0], x1 = x0, y0 = t.vertices_px[0][1], y1 = y0;
    for (const auto &v : t.vertices_px) {
      x0 = std::min(x0, v[0]), x1 = std::max(x1, v[0]);
      y0 = std::min(y0, v[1]), y1 = std::max(y1, v[1]);
    }
    // The box covers the pixels whose centres span the vertices.
    const int bx = std::max(0, int(std::floor(x0 + 0.5)));
    const int by = std::max(0, int(std::floor(y0 + 0.5)));
    const guint bw = guint(std::ceil(x1 + 0.5)) - bx;
    const guint bh = guint(std::ceil(y1 + 0.5)) - by;
    auto *roi = gst_buffer_add_video_region_of_interest_meta(
        buf, "poscom-target", bx, by, bw, bh);
    if (!roi) // a buffer someone else holds a reference to takes no meta
      return;
    roi->id = t.id;
    GstStructure *det = detection_params(t, view);
    set_detection_box(det, guint(bx), guint(by), bw, bh, width, height);
    gst_video_region_of_interest_meta_add_param(roi, det);
    gst_video_region_of_interest_meta_add_param(
        roi, gst_poscom_target_to_structure(&t));
  }
}

// The gray or luma samples of a frame as the detector reads them, without a
// copy: plane 0 of gray and planar YUV; for packed 4:2:2 (YUY2, UYVY) a
// two-byte pixel step from the luma byte (the detector reads channel 0).
cv::Mat luma_view(GstVideoFrame *frame) {
  const int width = GST_VIDEO_FRAME_WIDTH(frame);
  const int height = GST_VIDEO_FRAME_HEIGHT(frame);
  auto *data = static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(frame, 0));
  const size_t stride = size_t(GST_VIDEO_FRAME_PLANE_STRIDE(frame, 0));
  switch (GST_VIDEO_FRAME_FORMAT(frame)) {
  case GST_VIDEO_FORMAT_GRAY16_LE:
    return cv::Mat(height, width, CV_16UC1, data, stride);
  case GST_VIDEO_FORMAT_YUY2:
  case GST_VIDEO_FORMAT_UYVY:
    return cv::Mat(height, width, CV_8UC2,
                   data + GST_VIDEO_FRAME_COMP_POFFSET(frame, 0), stride);
  default:
    return cv::Mat(height, width, CV_8UC1, data, stride);
  }
}

} // namespace poscom::gstelement
