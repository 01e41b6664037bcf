// poscomjson: caps, one JSON line per buffer following the contract,
// timestamps carried over, `what`, skipped buffers.
#include "gst_fixture.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <vector>

using namespace poscom::test;
using nlohmann::json;

namespace {

GstBuffer *buffer_with(bool stereo, bool pose, GstClockTime pts) {
  GstBuffer *buf = buffer_from_mat(cv::Mat(48, 64, CV_8UC1), pts);
  const GstPoscomTarget t = synthetic_target(4, 0);
  if (stereo) {
    GstPoscomViewDetections v{GST_POSCOM_VIEW_LEFT,
                              64,
                              48,
                              1,
                              const_cast<GstPoscomTarget *>(&t),
                              0,
                              nullptr,
                              0,
                              nullptr};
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

namespace {

// ns since 1970 of "YYYY-MM-DDTHH:MM:SS.mmmZ", or -1 when it is not that.
int64_t parse_utc(const json &v) {
  if (!v.is_string())
    return -1;
  const std::string s = v.get<std::string>();
  std::tm tm{};
  int ms = -1;
  if (s.size() != 24 || s[23] != 'Z' ||
      std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3d", &tm.tm_year,
                  &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec,
                  &ms) != 7)
    return -1;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return int64_t(timegm(&tm)) * 1000000000 + int64_t(ms) * 1000000;
}

} // namespace

// Every line starts with schema_version 1; "source" is null in a pipeline.
// capture_utc comes from a timestamp/x-unix reference timestamp when the
// buffer has one (exact to the millisecond) ...
TEST(Json, CaptureUtcFromTheReferenceTimestamp) {
  GstHarness *h = json_harness("all");
  GstBuffer *buf = buffer_with(true, true, 40 * GST_MSECOND);
  GstCaps *unix_caps = gst_caps_new_empty_simple("timestamp/x-unix");
  // 2026-12-16T15:04:05.123456789Z
  gst_buffer_add_reference_timestamp_meta(
      buf, unix_caps, 1797433445123456789ULL, GST_CLOCK_TIME_NONE);
  gst_caps_unref(unix_caps);
  ASSERT_EQ(gst_harness_push(h, buf), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  const auto lines = lines_of(out);
  ASSERT_EQ(lines.size(), 3u); // left, right, poses
  for (const std::string &line : lines) {
    const auto o = nlohmann::ordered_json::parse(line);
    EXPECT_EQ(o.begin().key(), "schema_version") << line;
    const json j = json::parse(line);
    EXPECT_EQ(j["schema_version"], 1);
    EXPECT_EQ(j["pts_ns"], 40000000);
    EXPECT_EQ(j["capture_utc"], "2026-12-16T15:04:05.123Z");
    EXPECT_TRUE(j.contains("source") && j["source"].is_null());
  }
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

// ... else from the pipeline clock: base time + running time of the pts
// in wall-clock time, so two buffers 1 s apart in pts are 1 s apart in
// capture_utc, and the first lies near now.
TEST(Json, CaptureUtcFromThePipelineClock) {
  GstHarness *h = json_harness("poses");
  const int64_t now_ns = g_get_real_time() * 1000;
  ASSERT_EQ(gst_harness_push(h, buffer_with(false, true, 0)), GST_FLOW_OK);
  ASSERT_EQ(gst_harness_push(h, buffer_with(false, true, GST_SECOND)),
            GST_FLOW_OK);
  int64_t utc[2];
  for (int k = 0; k < 2; ++k) {
    GstBuffer *out = gst_harness_pull(h);
    const auto lines = lines_of(out);
    ASSERT_EQ(lines.size(), 1u);
    utc[k] = parse_utc(json::parse(lines[0])["capture_utc"]);
    ASSERT_GE(utc[k], 0) << lines[0];
    gst_buffer_unref(out);
  }
  EXPECT_NEAR(double(utc[1] - utc[0]), 1e9, 1.5e6); // ms resolution
  // The harness's clock starts with the element: within a minute of now
  // even on a loaded machine.
  EXPECT_LT(std::abs(double(utc[0] - now_ns)), 60e9);
  gst_harness_teardown(h);
}
