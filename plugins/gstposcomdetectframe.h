// What poscomdetect does with a frame besides detecting: reads its luma in
// place, maps limited-range levels, and tags the buffer with one region of
// interest per target. No element state.
#pragma once

#include "poscom/detect/detector.h"

#include <gst/poscom/poscom.h>
#include <gst/video/video.h>
#include <opencv2/core.hpp>
#include <vector>

namespace poscom::gstelement {

/// Limited-range 8-bit luma: the response's black and white levels (in
/// full-range DN) moved onto 16-235.
poscom::CameraResponse limited_range_response(poscom::CameraResponse r);

/// One GstVideoRegionOfInterestMeta per target (id = target id, a
/// "detection" and a "poscom-target" parameter structure).
void attach_roi_metas(GstBuffer *buf,
                      const std::vector<GstPoscomTarget> &targets,
                      GstPoscomView view, int width, int height);

/// The frame's gray or luma samples as the detector reads them, no copy.
cv::Mat luma_view(GstVideoFrame *frame);

} // namespace poscom::gstelement
