// poscomjson: caps, one JSON line per buffer following the contract,
// timestamps carried over, `what`, skipped buffers.
#include "gst_fixture.h"

#include <nlohmann/json.hpp>
#include <vector>

using namespace poscom::test;
using nlohmann::json;

namespace {

GstBuffer *buffer_with(bool stereo, bool pose, GstClockTime pts) {
  GstBuffer *buf = buffer_from_mat(cv::Mat(48, 64, CV_8UC1), pts);
  const GstPoscomTarget t = synthetic_target(4, 0);
  if (stereo) {
    GstPoscomViewDetections v{GST_POSCOM_VIEW_LEFT, 64, 48, 1,
                              const_cast<GstPoscomTarget *>(&t)};
    const GstPoscomPair pair{0, 0};
    gst_buffer_add_poscom_stereo_meta(buf, 2, &v, &v, pts, pts, 0, &pair, 1,
                                      FALSE);
  }
  if (pose) {
    GstPoscomPoseMeta *m = gst_buffer_add_poscom_pose_meta(buf, 2, "world");
    GstPoscomPose p{};
    p.id = 4;
    p.position_mm[2] = 1000.5;
    p.rotation[0] = p.rotation[4] = p.rotation[8] = 1;
    p.symmetry = "yaw-mod-180";
    gst_poscom_pose_meta_set_poses(m, &p, 1);
  }
  return buf;
}

std::vector<std::string> lines_of(GstBuffer *b) {
  GstMapInfo map;
  gst_buffer_map(b, &map, GST_MAP_READ);
  std::string text(reinterpret_cast<char *>(map.data), map.size);
  gst_buffer_unmap(b, &map);
  std::vector<std::string> out;
  size_t pos;
  while ((pos = text.find('\n')) != std::string::npos) {
    out.push_back(text.substr(0, pos));
    text.erase(0, pos + 1);
  }
  EXPECT_TRUE(text.empty()) << "every line ends in a newline";
  return out;
}

GstHarness *json_harness(const char *what) {
  gst_setup();
  GstHarness *h =
      gst_harness_new_parse((std::string("poscomjson what=") + what).c_str());
  gst_harness_set_src_caps_str(h, gray_caps(64, 48).c_str());
  return h;
}

} // namespace

TEST(Json, PosesLineAndCaps) {
  GstHarness *h = json_harness("auto");
  ASSERT_EQ(gst_harness_push(h, buffer_with(true, true, 250 * GST_MSECOND)),
            GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(GST_BUFFER_PTS(out), 250 * GST_MSECOND);
  GstCaps *caps = gst_pad_get_current_caps(h->sinkpad);
  EXPECT_TRUE(gst_structure_has_name(gst_caps_get_structure(caps, 0),
                                     "application/x-ndjson"));
  gst_caps_unref(caps);
  const auto lines = lines_of(out);
  ASSERT_EQ(lines.size(), 1u);
  const json j = json::parse(lines[0]);
  EXPECT_EQ(j["frame"], 2);
  EXPECT_EQ(j["pts_ns"], 250000000);
  EXPECT_EQ(j["reference"], "world");
  ASSERT_EQ(j["targets"].size(), 1u);
  const json &t = j["targets"][0];
  for (const char *key : {"id", "position_mm", "rotation", "vertices_mm",
                          "angle_deg", "rms_mm", "reprojection_px"})
    EXPECT_TRUE(t.contains(key)) << key;
  EXPECT_DOUBLE_EQ(t["position_mm"][2].get<double>(), 1000.5);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(Json, DetectionsOfBothViewsAndAll) {
  GstHarness *h = json_harness("detections");
  gst_harness_push(h, buffer_with(true, true, 0));
  GstBuffer *out = gst_harness_pull(h);
  auto lines = lines_of(out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(json::parse(lines[0])["view"], "left");
  EXPECT_EQ(json::parse(lines[1])["view"], "right");
  EXPECT_EQ(json::parse(lines[1])["targets"][0]["vertices_px"].size(), 8u);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  h = json_harness("all");
  gst_harness_push(h, buffer_with(true, true, 0));
  out = gst_harness_pull(h);
  lines = lines_of(out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_TRUE(json::parse(lines[2]).contains("reference"));
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

TEST(Json, BuffersWithoutMetaAreSkippedAndCounted) {
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomjson", nullptr);
  gst_util_set_object_arg(G_OBJECT(e), "what", "poses");
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  gst_harness_set_src_caps_str(h, gray_caps(64, 48).c_str());
  EXPECT_EQ(gst_harness_push(h, buffer_with(true, false, 0)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_push(h, buffer_with(false, true, GST_SECOND)),
            GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(GST_BUFFER_PTS(out), GST_SECOND);
  EXPECT_EQ(gst_harness_buffers_in_queue(h), 0u);
  guint64 skipped = 0, lines = 0;
  g_object_get(e, "skipped", &skipped, "lines", &lines, nullptr);
  EXPECT_EQ(skipped, 1u);
  EXPECT_EQ(lines, 1u);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);
}
