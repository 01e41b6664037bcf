// poscomstereo in a pair of harnesses (left pad sink_0 with the output,
// right pad sink_1), both fed GRAY8 caps of one size.
#pragma once

#include "gst_fixture.h"

namespace poscom::test {

struct StereoHarness {
  GstElement *element = nullptr;
  GstHarness *left = nullptr, *right = nullptr;

  explicit StereoHarness(const char *props = "", int width = 64,
                         int height = 48) {
    gst_setup();
    const std::string desc = std::string("poscomstereo ") + props;
    element = gst_parse_launch(desc.c_str(), nullptr);
    left = gst_harness_new_with_element(element, "sink_0", "src");
    right = gst_harness_new_with_element(element, "sink_1", nullptr);
    gst_harness_set_src_caps_str(left, gray_caps(width, height).c_str());
    gst_harness_set_src_caps_str(right, gray_caps(width, height).c_str());
  }
  ~StereoHarness() {
    gst_harness_teardown(right);
    gst_harness_teardown(left);
    gst_object_unref(element);
  }
  StereoHarness(const StereoHarness &) = delete;
  StereoHarness &operator=(const StereoHarness &) = delete;

  guint64 stat(const char *name) const {
    guint64 v = 0;
    g_object_get(element, name, &v, nullptr);
    return v;
  }
  void eos() {
    gst_harness_push_event(left, gst_event_new_eos());
    gst_harness_push_event(right, gst_event_new_eos());
  }
};

} // namespace poscom::test
