#include "gstposcomsidebyside.h"

#include "gstposcomcommon.h"

#include <cstring>

namespace poscom::gstelement {

bool same_format_and_size(const GstVideoInfo &a, const GstVideoInfo &b) {
  return GST_VIDEO_INFO_FORMAT(&a) == GST_VIDEO_INFO_FORMAT(&b) &&
         a.width == b.width && a.height == b.height;
}

GstVideoInfo side_by_side_info(const GstVideoInfo &view) {
  GstVideoInfo sbs;
  gst_video_info_set_format(&sbs, GST_VIDEO_INFO_FORMAT(&view), 2 * view.width,
                            view.height);
  sbs.fps_n = view.fps_n;
  sbs.fps_d = view.fps_d;
  sbs.par_n = view.par_n;
  sbs.par_d = view.par_d;
  GST_VIDEO_INFO_MULTIVIEW_MODE(&sbs) = GST_VIDEO_MULTIVIEW_MODE_SIDE_BY_SIDE;
  return sbs;
}

namespace {

// Black in one plane row of `bytes` bytes: luma 0 and neutral chroma
// (128) for YUV, 0 for gray and RGB.
void fill_black_row(const GstVideoFormatInfo *f, guint plane, guint8 *row,
                    int bytes) {
  if (!GST_VIDEO_FORMAT_INFO_IS_YUV(f)) {
    memset(row, 0, size_t(bytes));
    return;
  }
  if (GST_VIDEO_FORMAT_INFO_N_PLANES(f) > 1) { // planar / semi-planar
    memset(row, plane == 0 ? 0 : 128, size_t(bytes));
    return;
  }
  // Packed 4:2:2 (YUY2, UYVY): luma bytes at the Y component's offset.
  const guint y_off = GST_VIDEO_FORMAT_INFO_POFFSET(f, 0);
  for (int i = 0; i < bytes; ++i)
    row[i] = guint8((guint(i) % 2) == y_off % 2 ? 0 : 128);
}

// Both frames, plane by plane, into one twice as wide. A missing view
// (nullptr: its camera ended, on-view-end=continue) is black.
GstBuffer *compose_side_by_side(const GstVideoInfo *left,
                                const GstVideoInfo *right, GstBuffer *lb,
                                GstBuffer *rb) {
  if ((lb && !left) || (rb && !right) || (!lb && !rb))
    return nullptr;
  const GstVideoInfo &in = lb ? *left : *right;
  if (lb && rb && !same_format_and_size(*left, *right))
    return nullptr;
  GstVideoInfo out;
  gst_video_info_set_format(&out, GST_VIDEO_INFO_FORMAT(&in), 2 * in.width,
                            in.height);
  GstVideoFrame views[2], of;
  GstBuffer *bufs[2] = {lb, rb};
  for (int v = 0; v < 2; ++v) {
    if (bufs[v] &&
        !gst_video_frame_map(&views[v], &in, bufs[v], GST_MAP_READ)) {
      if (v == 1 && bufs[0])
        gst_video_frame_unmap(&views[0]);
      return nullptr;
    }
  }
  GstBuffer *ob = gst_buffer_new_allocate(nullptr, out.size, nullptr);
  gst_video_frame_map(&of, &out, ob, GST_MAP_WRITE);
  const GstVideoFrame &any = lb ? views[0] : views[1];
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&of); ++p) {
    const int rows = GST_VIDEO_FRAME_COMP_HEIGHT(&any, p);
    const int row_bytes = GST_VIDEO_FRAME_COMP_WIDTH(&any, p) *
                          GST_VIDEO_FRAME_COMP_PSTRIDE(&any, p);
    auto *dst = static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&of, p));
    for (int y = 0; y < rows; ++y) {
      guint8 *d = dst + y * GST_VIDEO_FRAME_PLANE_STRIDE(&of, p);
      for (int v = 0; v < 2; ++v) {
        guint8 *half = d + v * row_bytes;
        if (!bufs[v]) {
          fill_black_row(of.info.finfo, p, half, row_bytes);
          continue;
        }
        const auto *src =
            static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&views[v], p));
        memcpy(half, src + y * GST_VIDEO_FRAME_PLANE_STRIDE(&views[v], p),
               row_bytes);
      }
    }
  }
  gst_video_frame_unmap(&of);
  for (int v = 1; v >= 0; --v)
    if (bufs[v])
      gst_video_frame_unmap(&views[v]);
  gst_buffer_copy_into(ob, lb ? lb : rb, GST_BUFFER_COPY_TIMESTAMPS, 0, -1);
  return ob;
}

// The regions of interest of one view into the side-by-side frame: boxes
// shifted by the view's x offset, the normalised "detection" box refitted
// to the wider frame, each tagged with its view.
void copy_rois(GstBuffer *out, GstBuffer *view_buf, guint x_offset,
               const char *view, int out_width, int out_height) {
  gpointer state = nullptr;
  while (GstMeta *m = gst_buffer_iterate_meta_filtered(
             view_buf, &state, GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE)) {
    auto *in = reinterpret_cast<GstVideoRegionOfInterestMeta *>(m);
    GstVideoRegionOfInterestMeta *roi =
        gst_buffer_add_video_region_of_interest_meta_id(
            out, in->roi_type, in->x + x_offset, in->y, in->w, in->h);
    roi->id = in->id;
    roi->parent_id = in->parent_id;
    bool tagged = false;
    for (GList *l = in->params; l; l = l->next) {
      GstStructure *p =
          gst_structure_copy(static_cast<GstStructure *>(l->data));
      if (gst_structure_has_name(p, "detection")) {
        set_detection_box(p, roi->x, roi->y, roi->w, roi->h, out_width,
                          out_height);
        gst_structure_set(p, "view", G_TYPE_STRING, view, nullptr);
        tagged = true;
      }
      gst_video_region_of_interest_meta_add_param(roi, p);
    }
    if (!tagged)
      gst_video_region_of_interest_meta_add_param(
          roi, gst_structure_new("poscom-view", "view", G_TYPE_STRING, view,
                                 nullptr));
  }
}

} // namespace

GstBuffer *side_by_side_picture(const GstVideoInfo *left,
                                const GstVideoInfo *right, GstBuffer *lb,
                                GstBuffer *rb) {
  GstBuffer *out = compose_side_by_side(left, right, lb, rb);
  const GstVideoInfo *info = lb ? left : right;
  if (!out || !info)
    return out;
  if (lb)
    copy_rois(out, lb, 0, "left", 2 * info->width, info->height);
  if (rb)
    copy_rois(out, rb, guint(info->width), "right", 2 * info->width,
              info->height);
  return out;
}

} // namespace poscom::gstelement
