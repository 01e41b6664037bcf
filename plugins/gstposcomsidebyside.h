// The side-by-side picture of poscomstereo: both views plane by plane in
// one frame twice as wide (a view that ended is black), and the regions of
// interest of both views carried into it. No pairing in here.
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

namespace poscom::gstelement {

/// Whether two views can stand side by side: one format, one size.
bool same_format_and_size(const GstVideoInfo &a, const GstVideoInfo &b);

/// The video info of the side-by-side frame of two views described by
/// `view`: twice as wide, its frame rate and pixel aspect ratio,
/// multiview-mode=side-by-side.
GstVideoInfo side_by_side_info(const GstVideoInfo &view);

/// The side-by-side frame of the left buffer `lb` and the right buffer `rb`
/// (either may be nullptr: that view ended and is black), with both views'
/// #GstVideoRegionOfInterestMeta (the right view's shifted by the left
/// width, "detection" boxes refitted, tagged with "view") and the
/// timestamps of the left buffer (the right one when there is no left).
/// `left` and `right` are the views' video infos, nullptr when unknown.
/// nullptr when the views cannot be mapped or do not match.
GstBuffer *side_by_side_picture(const GstVideoInfo *left,
                                const GstVideoInfo *right, GstBuffer *lb,
                                GstBuffer *rb);

} // namespace poscom::gstelement
