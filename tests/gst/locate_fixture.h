// Shared helpers of the poscomlocate tests: the detections of the default
// cell, a buffer carrying them as poscomstereo's meta, and a harness around
// poscomlocate with the true calibration.
#pragma once

#include "gst_fixture.h"

#include "gst/poscom/poscom-bridge.h"
#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"

namespace poscom::test {

struct Views {
  ViewDetections left, right;
};

/// Both views of the default cell detected once per program.
inline const Views &default_views() {
  static const Views v = [] {
    const Detector det(Catalog::thesis_default());
    return Views{det.detect(default_pair().left.image),
                 det.detect(default_pair().right.image)};
  }();
  return v;
}

/// A left-view buffer with the stereo meta poscomstereo would attach.
inline GstBuffer *stereo_buffer(const ViewDetections &left,
                                const ViewDetections &right, GstClockTime pts,
                                guint64 frame = 0) {
  GstBuffer *buf = buffer_from_mat(default_pair().left.image, pts);
  auto l = gstbridge::to_c_targets(left);
  auto r = gstbridge::to_c_targets(right);
  const auto &img = default_pair().left.image;
  GstPoscomViewDetections lv{GST_POSCOM_VIEW_LEFT,
                             img.cols,
                             img.rows,
                             guint(l.size()),
                             l.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  GstPoscomViewDetections rv{GST_POSCOM_VIEW_RIGHT,
                             img.cols,
                             img.rows,
                             guint(r.size()),
                             r.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  gst_buffer_add_poscom_stereo_meta(buf, frame, &lv, &rv, pts, pts, 0, nullptr,
                                    0, FALSE);
  return buf;
}

/// poscomlocate with the default cell's calibration, caps of its images.
inline GstHarness *locate_harness(GstElement **element,
                                  const char *reference = "") {
  gst_setup();
  *element = gst_element_factory_make("poscomlocate", nullptr);
  g_object_set(*element, "calibration", default_calibration().c_str(),
               "reference", reference, nullptr);
  GstHarness *h = gst_harness_new_with_element(*element, "sink", "src");
  const auto &img = default_pair().left.image;
  gst_harness_set_src_caps_str(h, gray_caps(img.cols, img.rows).c_str());
  return h;
}

} // namespace poscom::test
