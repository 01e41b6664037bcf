// poscomdetect: caps, meta contents against the library and the rendered
// ground truth, ROI metas, no frame copy, formats, messages, properties,
// errors on bad files.
#include "gst_fixture.h"

#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/response_file.h"
#include "poscom/stereo/dlt_calibration.h"
#include "poscom/stereo/dlt_model.h"

#include <fstream>

using namespace poscom::test;

namespace {

const poscom::RenderedView &left_view() { return default_pair().left; }
int width() { return left_view().image.cols; }
int height() { return left_view().image.rows; }

GstHarness *detect_harness(const char *props = "",
                           const char *format = "GRAY8") {
  gst_setup();
  const std::string desc = std::string("poscomdetect ") + props;
  GstHarness *h = gst_harness_new_parse(desc.c_str());
  gst_harness_set_src_caps_str(h, gray_caps(width(), height(), format).c_str());
  return h;
}

// Largest vertex distance to the truth of the same id, modulo the half turn.
double vertex_error_px(const GstPoscomTarget &t) {
  for (const auto &truth : left_view().truth) {
    if (truth.id != t.id)
      continue;
    double best = 1e9;
    for (bool half : {false, true}) {
      double worst = 0;
      for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i) {
        const int j = half ? poscom::TargetGeometry::kHalfTurn[i] : i;
        const Eigen::Vector2d d =
            Eigen::Vector2d(t.vertices_px[i][0], t.vertices_px[i][1]) -
            truth.vertices_px[j];
        worst = std::max(worst, d.norm());
      }
      best = std::min(best, worst);
    }
    return best;
  }
  return 1e9;
}

GstPoscomDetectionMeta *push_pull(GstHarness *h, GstBuffer **out) {
  EXPECT_EQ(gst_harness_push(h, buffer_from_mat(left_view().image, 0)),
            GST_FLOW_OK);
  *out = gst_harness_pull(h);
  return *out ? gst_buffer_get_poscom_detection_meta(*out) : nullptr;
}

} // namespace

TEST(Detect, RefusesColourCaps) {
  gst_setup();
  GstHarness *h = gst_harness_new("poscomdetect");
  GstCaps *rgb = gst_caps_from_string("video/x-raw,format=RGB,width=64,"
                                      "height=48,framerate=10/1");
  EXPECT_FALSE(gst_pad_query_accept_caps(h->srcpad, rgb) &&
               gst_pad_peer_query_accept_caps(h->srcpad, rgb));
  gst_caps_unref(rgb);
  gst_harness_teardown(h);
}

// The meta holds exactly what the library finds on the same pixels, and
// that is within 0.1 px of the rendered truth.
TEST(Detect, MetaEqualsLibraryAndTruth) {
  GstHarness *h = detect_harness();
  GstBuffer *out = nullptr;
  GstPoscomDetectionMeta *m = push_pull(h, &out);
  ASSERT_NE(m, nullptr);
  const poscom::Detector det(poscom::Catalog::thesis_default());
  const poscom::ViewDetections lib = det.detect(left_view().image);
  ASSERT_EQ(m->detections.n_targets, lib.targets.size());
  EXPECT_EQ(m->detections.width, width());
  EXPECT_EQ(m->detections.view, GST_POSCOM_VIEW_LEFT);
  int in_view = 0;
  for (const auto &t : left_view().truth)
    in_view += t.in_view;
  EXPECT_GE(int(m->detections.n_targets), in_view - 1);
  double worst = 0;
  for (guint k = 0; k < m->detections.n_targets; ++k) {
    const GstPoscomTarget &t = m->detections.targets[k];
    EXPECT_EQ(t.id, lib.targets[k].id);
    for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i) {
      EXPECT_EQ(t.vertices_px[i][0], lib.targets[k].vertices_px[i].x());
      EXPECT_EQ(t.vertices_px[i][1], lib.targets[k].vertices_px[i].y());
    }
    const double e = vertex_error_px(t);
    EXPECT_LT(e, 0.1) << "id " << t.id;
    worst = std::max(worst, e);
  }
  std::printf("[ figures  ] %u of %d in-view targets, worst vertex error "
              "%.4f px\n",
              m->detections.n_targets, in_view, worst);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

// threads=2 gives the metas of threads=1, value for value, on full and on
// tracked frames (the same frame pushed again is tracked).
TEST(Detect, ThreadsGiveTheSameMeta) {
  GstHarness *one = detect_harness("response=fixed threads=1");
  GstHarness *two = detect_harness("response=fixed threads=2");
  int compared = 0;
  for (int f = 0; f < 3; ++f) {
    GstBuffer *a = nullptr, *b = nullptr;
    ASSERT_EQ(gst_harness_push(one, buffer_from_mat(left_view().image,
                                                    f * 100 * GST_MSECOND)),
              GST_FLOW_OK);
    ASSERT_EQ(gst_harness_push(two, buffer_from_mat(left_view().image,
                                                    f * 100 * GST_MSECOND)),
              GST_FLOW_OK);
    a = gst_harness_pull(one);
    b = gst_harness_pull(two);
    const GstPoscomDetectionMeta *ma = gst_buffer_get_poscom_detection_meta(a),
                                 *mb = gst_buffer_get_poscom_detection_meta(b);
    ASSERT_NE(ma, nullptr);
    ASSERT_NE(mb, nullptr);
    ASSERT_EQ(ma->detections.n_targets, mb->detections.n_targets);
    for (guint k = 0; k < ma->detections.n_targets; ++k) {
      const GstPoscomTarget &ta = ma->detections.targets[k],
                            &tb = mb->detections.targets[k];
      EXPECT_EQ(ta.id, tb.id);
      for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i)
        for (int c = 0; c < 2; ++c)
          EXPECT_EQ(ta.vertices_px[i][c], tb.vertices_px[i][c]);
      ++compared;
    }
    gst_buffer_unref(a);
    gst_buffer_unref(b);
  }
  guint64 tracked = 0;
  GstElement *e = gst_harness_find_element(two, "poscomdetect");
  g_object_get(e, "tracked-frames", &tracked, nullptr);
  gst_object_unref(e);
  EXPECT_EQ(tracked, 2u);
  EXPECT_GE(compared, 18);
  gst_harness_teardown(one);
  gst_harness_teardown(two);
}

TEST(Detect, RegionOfInterestMetas) {
  GstHarness *h = detect_harness();
  GstBuffer *out = nullptr;
  GstPoscomDetectionMeta *m = push_pull(h, &out);
  ASSERT_NE(m, nullptr);
  guint n = 0;
  gpointer state = nullptr;
  GstMeta *meta;
  while ((meta = gst_buffer_iterate_meta_filtered(
              out, &state, GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE))) {
    auto *roi = reinterpret_cast<GstVideoRegionOfInterestMeta *>(meta);
    EXPECT_EQ(roi->roi_type, g_quark_from_string("poscom-target"));
    GstStructure *p =
        gst_video_region_of_interest_meta_get_param(roi, "poscom-target");
    ASSERT_NE(p, nullptr);
    int id = -1;
    gst_structure_get_int(p, "id", &id);
    // The ROI id is the target id (the thesis ids are unique in a view).
    const GstPoscomTarget *found = nullptr;
    for (guint k = 0; k < m->detections.n_targets; ++k)
      if (m->detections.targets[k].id == roi->id)
        found = &m->detections.targets[k];
    ASSERT_NE(found, nullptr) << roi->id;
    const GstPoscomTarget &t = *found;
    EXPECT_EQ(id, t.id);
    // What DL Streamer and other analytics readers take.
    GstStructure *d =
        gst_video_region_of_interest_meta_get_param(roi, "detection");
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(std::string(gst_structure_get_string(d, "label")),
              "poscom-" + std::to_string(t.id));
    EXPECT_EQ(std::string(gst_structure_get_string(d, "view")), "left");
    double conf = -1, x_min = -1, x_max = -1;
    gst_structure_get_double(d, "confidence", &conf);
    gst_structure_get_double(d, "x_min", &x_min);
    gst_structure_get_double(d, "x_max", &x_max);
    EXPECT_DOUBLE_EQ(conf, t.score);
    EXPECT_DOUBLE_EQ(x_min, double(roi->x) / width());
    EXPECT_DOUBLE_EQ(x_max, double(roi->x + roi->w) / width());
    // The box holds every vertex.
    for (const auto &v : t.vertices_px) {
      EXPECT_GE(v[0], roi->x - 0.5);
      EXPECT_LE(v[0], roi->x + roi->w - 0.5);
      EXPECT_GE(v[1], roi->y - 0.5);
      EXPECT_LE(v[1], roi->y + roi->h - 0.5);
    }
    ++n;
  }
  EXPECT_EQ(n, m->detections.n_targets);
  EXPECT_GT(n, 0u);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

// Passthrough: the same GstMemory and bytes come out, even when the caller
// keeps a reference (the buffer is not writable then).
TEST(Detect, NoFrameCopy) {
  GstHarness *h = detect_harness();
  GstBuffer *in = buffer_from_mat(left_view().image, 0);
  GstMemory *mem = gst_buffer_peek_memory(in, 0);
  GstMapInfo map_in;
  gst_buffer_map(in, &map_in, GST_MAP_READ);
  const guint8 *data = map_in.data;
  gst_buffer_unmap(in, &map_in);
  ASSERT_EQ(gst_harness_push(h, gst_buffer_ref(in)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(gst_buffer_peek_memory(out, 0), mem);
  GstMapInfo map_out;
  gst_buffer_map(out, &map_out, GST_MAP_READ);
  EXPECT_EQ(map_out.data, data);
  gst_buffer_unmap(out, &map_out);
  EXPECT_NE(gst_buffer_get_poscom_detection_meta(out), nullptr);
  EXPECT_EQ(gst_buffer_get_poscom_detection_meta(in), nullptr); // untouched
  gst_buffer_unref(out);
  gst_buffer_unref(in);
  gst_harness_teardown(h);
}

// 16-bit (x257, same linear light) and the Y plane of I420 find the same.
TEST(Detect, Gray16AndI420) {
  GstHarness *h8 = detect_harness();
  GstBuffer *o8 = nullptr;
  GstPoscomDetectionMeta *m8 = push_pull(h8, &o8);
  ASSERT_NE(m8, nullptr);
  GstHarness *h16 = detect_harness("", "GRAY16_LE");
  cv::Mat img16;
  left_view().image.convertTo(img16, CV_16UC1, 257.0);
  ASSERT_EQ(gst_harness_push(h16, buffer_from_mat(img16, 0)), GST_FLOW_OK);
  GstBuffer *o16 = gst_harness_pull(h16);
  auto *m16 = gst_buffer_get_poscom_detection_meta(o16);
  ASSERT_NE(m16, nullptr);
  ASSERT_EQ(m16->detections.n_targets, m8->detections.n_targets);
  for (guint k = 0; k < m8->detections.n_targets; ++k) {
    EXPECT_EQ(m16->detections.targets[k].id, m8->detections.targets[k].id);
    EXPECT_NEAR(m16->detections.targets[k].vertices_px[0][0],
                m8->detections.targets[k].vertices_px[0][0], 0.02);
  }
  // I420: Y plane = the gray image, chroma neutral, full range (the caps
  // say so: limited range is mapped, test_live checks that).
  GstHarness *hy = detect_harness("", "I420");
  gst_harness_set_src_caps_str(
      hy,
      (gray_caps(width(), height(), "I420") + ",colorimetry=1:4:0:0").c_str());
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_I420, width(), height());
  GstBuffer *yuv = gst_buffer_new_allocate(nullptr, info.size, nullptr);
  GstVideoFrame f;
  gst_video_frame_map(&f, &info, yuv, GST_MAP_WRITE);
  for (int y = 0; y < height(); ++y)
    memcpy(static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) +
               y * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0),
           left_view().image.ptr(y), width());
  for (int p = 1; p < 3; ++p)
    memset(GST_VIDEO_FRAME_PLANE_DATA(&f, p), 128,
           GST_VIDEO_FRAME_PLANE_STRIDE(&f, p) *
               GST_VIDEO_FRAME_COMP_HEIGHT(&f, p));
  gst_video_frame_unmap(&f);
  ASSERT_EQ(gst_harness_push(hy, yuv), GST_FLOW_OK);
  GstBuffer *oy = gst_harness_pull(hy);
  auto *my = gst_buffer_get_poscom_detection_meta(oy);
  ASSERT_NE(my, nullptr);
  ASSERT_EQ(my->detections.n_targets, m8->detections.n_targets);
  EXPECT_EQ(0, memcmp(my->detections.targets, m8->detections.targets,
                      sizeof(GstPoscomTarget) * m8->detections.n_targets));
  for (GstBuffer *b : {o8, o16, oy})
    gst_buffer_unref(b);
  for (GstHarness *h : {h8, h16, hy})
    gst_harness_teardown(h);
}

TEST(Detect, MessagesAndStatistics) {
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomdetect", nullptr);
  // The library's default response (gamma 1 given), as the checks assume.
  gst_util_set_object_arg(G_OBJECT(e), "response", "fixed");
  gst_util_set_object_arg(G_OBJECT(e), "view", "right");
  g_object_set(e, "post-messages", TRUE, nullptr);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  gst_harness_set_src_caps_str(h, gray_caps(width(), height()).c_str());
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  GstBuffer *out = nullptr;
  GstPoscomDetectionMeta *m = push_pull(h, &out);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->detections.view, GST_POSCOM_VIEW_RIGHT);
  GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT);
  ASSERT_NE(msg, nullptr);
  const GstStructure *s = gst_message_get_structure(msg);
  EXPECT_TRUE(gst_structure_has_name(s, "poscom-detections"));
  EXPECT_STREQ(gst_structure_get_string(s, "view"), "right");
  EXPECT_EQ(gst_value_array_get_size(gst_structure_get_value(s, "targets")),
            m->detections.n_targets);
  // Targets refined with their own radial term: at most all of them.
  guint curved = G_MAXUINT;
  EXPECT_TRUE(gst_structure_get_uint(s, "curved", &curved));
  EXPECT_LE(curved, m->detections.n_targets);
  gst_message_unref(msg);
  guint64 frames = 0, targets = 0;
  g_object_get(e, "frames", &frames, "targets", &targets, nullptr);
  EXPECT_EQ(frames, 1u);
  EXPECT_EQ(targets, m->detections.n_targets);
  gst_buffer_unref(out);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

namespace {

// Blinds or a grille of 10 px bands: every edge a plausible stripe side
// (tests/detect/test_bad_input.cpp), so the detector stops at its work
// bounds.
cv::Mat stripe_texture(int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<uchar>(y, x) = ((x / 10 + y / 40) % 2) ? 230 : 20;
  return m;
}

} // namespace

// truncated-frames counts the frames that hit a work bound, the posted
// message flags them, and READY->PAUSED resets the counter.
TEST(Detect, TruncatedFramesCounted) {
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomdetect", nullptr);
  // The library's default response (gamma 1 given), as the checks assume.
  gst_util_set_object_arg(G_OBJECT(e), "response", "fixed");
  g_object_set(e, "post-messages", TRUE, nullptr);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  gst_harness_set_src_caps_str(h, gray_caps(width(), height()).c_str());
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  auto truncated_frames = [e] {
    guint64 n = G_MAXUINT64;
    g_object_get(e, "truncated-frames", &n, nullptr);
    return n;
  };
  auto message_truncated = [bus] {
    GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT);
    EXPECT_NE(msg, nullptr);
    gboolean t = -1;
    if (msg) {
      EXPECT_TRUE(gst_structure_get_boolean(gst_message_get_structure(msg),
                                            "truncated", &t));
      gst_message_unref(msg);
    }
    return t;
  };
  EXPECT_EQ(truncated_frames(), 0u);
  GstBuffer *out = nullptr;
  GstPoscomDetectionMeta *m = push_pull(h, &out); // the rendered cell
  ASSERT_NE(m, nullptr);
  EXPECT_GT(m->detections.n_targets, 0u);
  gst_buffer_unref(out);
  EXPECT_EQ(truncated_frames(), 0u);
  EXPECT_EQ(message_truncated(), FALSE);
  ASSERT_EQ(gst_harness_push(
                h, buffer_from_mat(stripe_texture(width(), height()), 1)),
            GST_FLOW_OK);
  out = gst_harness_pull(h);
  ASSERT_NE(out, nullptr);
  gst_buffer_unref(out);
  EXPECT_EQ(truncated_frames(), 1u);
  EXPECT_EQ(message_truncated(), TRUE);
  m = push_pull(h, &out); // a normal frame again: counted, not truncated
  ASSERT_NE(m, nullptr);
  gst_buffer_unref(out);
  EXPECT_EQ(truncated_frames(), 1u);
  EXPECT_EQ(message_truncated(), FALSE);
  guint64 frames = 0;
  g_object_get(e, "frames", &frames, nullptr);
  EXPECT_EQ(frames, 3u);
  gst_element_set_state(e, GST_STATE_READY);
  gst_element_set_state(e, GST_STATE_PAUSED);
  EXPECT_EQ(truncated_frames(), 0u);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

// A catalog set while playing applies from the next frame on.
TEST(Detect, CatalogChangeWhilePlaying) {
  const std::string dir = temp_dir("detect-catalog");
  const poscom::Catalog all = poscom::Catalog::thesis_default();
  poscom::save_catalog(poscom::Catalog({*all.find(4)}, "test"),
                       dir + "/only4.json");
  gst_setup();
  GstElement *det = gst_element_factory_make("poscomdetect", nullptr);
  // A one-id catalog can never fix an unknown response: gamma 1 given.
  gst_util_set_object_arg(G_OBJECT(det), "response", "fixed");
  GstHarness *h = gst_harness_new_with_element(det, "sink", "src");
  gst_harness_set_src_caps_str(h, gray_caps(width(), height()).c_str());
  GstBuffer *out = nullptr;
  auto *m = push_pull(h, &out);
  ASSERT_NE(m, nullptr);
  EXPECT_GT(m->detections.n_targets, 1u);
  gst_buffer_unref(out);
  g_object_set(det, "catalog", (dir + "/only4.json").c_str(), nullptr);
  m = push_pull(h, &out);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->detections.n_targets, 1u);
  EXPECT_EQ(m->detections.targets[0].id, 4);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(det);
}

// A bad file fails READY->PAUSED with an error naming it, before buffers.
TEST(Detect, BadFilesFailTheStateChange) {
  gst_setup();
  const std::string dir = temp_dir("detect-bad");
  { std::ofstream(dir + "/broken.json") << "{ \"poscom_catalog\": 1, "; }
  {
    std::ofstream(dir + "/gamma0.json")
        << "{ \"poscom_camera_response\": 1, \"gamma\": 0 }";
  }
  for (const std::string &prop :
       {"catalog=" + dir + "/missing.json", "catalog=" + dir + "/broken.json",
        "calibration=" + dir + "/missing.yml",
        "response-file=" + dir + "/missing.json",
        "response-file=" + dir + "/gamma0.json"}) {
    const std::string desc =
        "videotestsrc num-buffers=1 ! video/x-raw,format=GRAY8 ! "
        "poscomdetect " +
        prop + " ! fakesink";
    GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(gst_element_set_state(p, GST_STATE_PAUSED),
              GST_STATE_CHANGE_FAILURE);
    GstBus *bus = gst_element_get_bus(p);
    const std::string err = bus_error(bus);
    const std::string file = prop.substr(prop.find('=') + 1);
    EXPECT_NE(err.find(file), std::string::npos) << err;
    if (file.find("gamma0") != std::string::npos) { // and the field
      EXPECT_NE(err.find("gamma: must be in"), std::string::npos) << err;
    }
    gst_object_unref(bus);
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
  }
}

// A thesis DLT calibration (the model poscom-calibrate writes by default)
// straightens edges in poscomdetect through its lens polynomial, as a
// pinhole file does through OpenCV's distortion: the default rig (k1 -0.05)
// fitted by a cubic DLT from exact projections of points in its view.
TEST(Detect, DltCalibrationStraightensEdges) {
  const auto rig = poscom::load_stereo_calibration(default_calibration());
  std::vector<poscom::Correspondence> corr;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 7; ++j)
      for (double z : {850.0, 1000.0, 1150.0}) {
        poscom::Correspondence c;
        c.world_mm = {(i - 4) * 70.0 + 40, (j - 3) * 70.0, z};
        auto l = rig->project(0, c.world_mm), r = rig->project(1, c.world_mm);
        if (!l || !r)
          continue;
        c.px[0] = *l, c.px[1] = *r;
        corr.push_back(c);
      }
  poscom::CalibrationOptions co;
  co.image_width = width();
  co.image_height = height();
  const auto dlt = poscom::calibrate_dlt(corr, co);
  const std::string path = temp_dir("dlt") + "/dlt.yml";
  poscom::save_stereo_calibration(poscom::DltStereoModel(dlt.params), path);

  double worst[2] = {0, 0};
  guint found[2] = {0, 0};
  for (int with_dlt = 0; with_dlt < 2; ++with_dlt) {
    const std::string props = with_dlt ? "calibration=" + path : "";
    GstHarness *h = detect_harness(props.c_str());
    GstBuffer *out = nullptr;
    GstPoscomDetectionMeta *m = push_pull(h, &out);
    ASSERT_NE(m, nullptr);
    found[with_dlt] = m->detections.n_targets;
    for (guint k = 0; k < m->detections.n_targets; ++k)
      worst[with_dlt] =
          std::max(worst[with_dlt], vertex_error_px(m->detections.targets[k]));
    gst_buffer_unref(out);
    gst_harness_teardown(h);
  }
  std::printf("[ figures  ] worst vertex error: no calibration %.4f px (%u "
              "targets), dlt calibration %.4f px (%u)\n",
              worst[0], found[0], worst[1], found[1]);
  EXPECT_EQ(found[1], found[0]);
  EXPECT_LT(worst[1], 0.1);
  EXPECT_LT(worst[1], worst[0]);
}

// response=auto (the default) on a camera in video mode: the first frame
// fixes the response from its seven ids and names every target as a
// detector told gamma 0.45 does; the estimate is a property and a message.
TEST(Detect, AutoResponseOfAVideoModeCamera) {
  gst_setup();
  poscom::Scene scene = poscom::make_default_cell();
  scene.conditions.gamma = 0.45;
  const poscom::RenderedView view = poscom::render_view(scene, 0);
  poscom::DetectorOptions given;
  given.response.gamma = 0.45;
  const auto truth = poscom::Detector(poscom::Catalog::thesis_default(), given)
                         .detect(view.image);
  ASSERT_EQ(truth.targets.size(), 7u);
  GstElement *e = gst_element_factory_make("poscomdetect", nullptr);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  gst_harness_set_src_caps_str(
      h, gray_caps(view.image.cols, view.image.rows).c_str());
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  ASSERT_EQ(gst_harness_push(h, buffer_from_mat(view.image, 0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_detection_meta(out);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->detections.n_targets, 7u);
  for (guint i = 0; i < 7; ++i)
    EXPECT_EQ(m->detections.targets[i].id, truth.targets[i].id);
  gst_buffer_unref(out);
  gdouble gamma = 0;
  gboolean established = FALSE;
  g_object_get(e, "estimated-gamma", &gamma, "response-established",
               &established, nullptr);
  EXPECT_TRUE(established);
  EXPECT_NEAR(gamma, 0.45, 0.02);
  GstMessage *msg = nullptr;
  bool seen = false;
  while ((msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT))) {
    const GstStructure *s = gst_message_get_structure(msg);
    if (gst_structure_has_name(s, "poscom-response")) {
      double g = 0;
      EXPECT_TRUE(gst_structure_get_double(s, "gamma", &g));
      EXPECT_NEAR(g, 0.45, 0.02);
      seen = true;
    }
    gst_message_unref(msg);
  }
  EXPECT_TRUE(seen);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
}

namespace {

/// Pops the bus's warnings, each expected to contain `text`; their count.
int pop_warnings(GstBus *bus, const char *text) {
  int warnings = 0;
  while (GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
    GError *err = nullptr;
    gst_message_parse_warning(msg, &err, nullptr);
    EXPECT_NE(std::string(err->message).find(text), std::string::npos)
        << err->message;
    g_error_free(err);
    gst_message_unref(msg);
    ++warnings;
  }
  return warnings;
}

} // namespace

// Too much exposure: the cards clip, nothing is named, the counter and one
// warning (not one per frame) say what to change.
TEST(Detect, SaturatedTargetsWarnOnce) {
  gst_setup();
  poscom::Scene scene = poscom::make_default_cell();
  scene.conditions.lighting_gain = 1.3;
  const poscom::RenderedView view = poscom::render_view(scene, 0);
  GstElement *e = gst_element_factory_make("poscomdetect", nullptr);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  gst_harness_set_src_caps_str(
      h, gray_caps(view.image.cols, view.image.rows).c_str());
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(gst_harness_push(h, buffer_from_mat(view.image, i)), GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(h);
    auto *m = gst_buffer_get_poscom_detection_meta(out);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->detections.n_targets, 0u);
    gst_buffer_unref(out);
  }
  guint64 saturated = 0;
  g_object_get(e, "saturated", &saturated, nullptr);
  EXPECT_GE(saturated, 3u * 6u); // six or seven targets in each frame
  EXPECT_EQ(pop_warnings(bus, "saturated: lower exposure or gain"), 1);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
}

namespace {

/// Lens-hint warnings posted over `frames` pushes of the default cell's
/// left view with k1 as given (no calibration on the element).
int lens_warnings(double k1, int frames) {
  poscom::Scene scene = poscom::make_default_cell();
  scene.cameras[0].intrinsics.D.setZero();
  scene.cameras[0].intrinsics.D(0) = k1;
  const poscom::RenderedView view = poscom::render_view(scene, 0);
  GstElement *e = gst_element_factory_make("poscomdetect", nullptr);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  gst_harness_set_src_caps_str(
      h, gray_caps(view.image.cols, view.image.rows).c_str());
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  for (int i = 0; i < frames; ++i) {
    EXPECT_EQ(gst_harness_push(h, buffer_from_mat(view.image, i)), GST_FLOW_OK);
    gst_buffer_unref(gst_harness_pull(h));
  }
  const int warnings = pop_warnings(bus, "set calibration=");
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
  return warnings;
}

} // namespace

// With no calibration a lens that bends the edges is said once (the
// targets are refined with their own radial term, 3x less accurate than
// the lens known); a straight lens is not.
TEST(Detect, BentEdgesHintTheCalibrationOnce) {
  gst_setup();
  EXPECT_EQ(lens_warnings(-0.25, 8), 1);
  EXPECT_EQ(lens_warnings(0.0, 8), 0);
}

namespace {

struct Rgb {
  int r, g, b;
};

Rgb rgb_at(GstBuffer *b, int width, double x, double y) {
  GstMapInfo map;
  gst_buffer_map(b, &map, GST_MAP_READ);
  const int stride = (3 * width + 3) & ~3; // GStreamer pads RGB rows to 4
  const guint8 *p =
      map.data + int(std::lround(y)) * stride + 3 * int(std::lround(x));
  const Rgb c{p[0], p[1], p[2]};
  gst_buffer_unmap(b, &map);
  return c;
}

// The midpoint of each outline side of a target drawn in `hue`.
int sides_drawn(GstBuffer *b, int width, const GstPoscomTarget &t,
                bool (*hue)(const Rgb &)) {
  int drawn = 0;
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 4; ++i) {
      const auto *p = t.vertices_px[4 * s + i];
      const auto *q = t.vertices_px[4 * s + (i + 1) % 4];
      drawn += hue(rgb_at(b, width, (p[0] + q[0]) / 2, (p[1] + q[1]) / 2));
    }
  return drawn;
}

bool magenta(const Rgb &c) { return c.r > 200 && c.g < 60 && c.b > 200; }
bool orange(const Rgb &c) {
  return c.r > 200 && c.g > 100 && c.g < 180 && c.b < 60;
}

// One pass of a rendered frame through detect, RGB and the overlay.
struct OverlaidFrame {
  GstBuffer *out = nullptr;
  GstPoscomViewDetections dets{};
  guint64 unnamed_drawn = 0;
  ~OverlaidFrame() {
    if (out)
      gst_buffer_unref(out);
  }
};

void detect_and_overlay(const cv::Mat &image, OverlaidFrame *f) {
  gst_setup();
  GstHarness *h = gst_harness_new_parse(
      "poscomdetect ! videoconvert ! video/x-raw,format=RGB ! "
      "poscomoverlay name=o");
  gst_harness_set_src_caps_str(h, gray_caps(image.cols, image.rows).c_str());
  ASSERT_EQ(gst_harness_push(h, buffer_from_mat(image, 0)), GST_FLOW_OK);
  f->out = gst_harness_pull(h);
  ASSERT_NE(f->out, nullptr);
  auto *m = gst_buffer_get_poscom_detection_meta(f->out);
  ASSERT_NE(m, nullptr);
  f->dets = m->detections; // borrowed from the buffer f holds
  GstElement *o = gst_bin_get_by_name(GST_BIN(h->element), "o");
  g_object_get(o, "unnamed-drawn", &f->unnamed_drawn, nullptr);
  gst_object_unref(o);
  gst_harness_teardown(h);
}

} // namespace

// Saturated targets travel in the meta (through videoconvert) and are
// outlined in magenta, so the user sees what the warning is about.
TEST(Detect, SaturatedTargetsInTheMetaAndTheOverlay) {
  poscom::Scene scene = poscom::make_default_cell();
  scene.conditions.lighting_gain = 1.3;
  const cv::Mat image = poscom::render_view(scene, 0).image;
  OverlaidFrame f;
  detect_and_overlay(image, &f);
  const GstPoscomViewDetections &d = f.dets;
  EXPECT_EQ(d.n_targets, 0u);
  EXPECT_EQ(d.n_unidentified, 0u);
  EXPECT_GE(d.n_saturated, 6u); // six or seven of seven clip
  EXPECT_EQ(f.unnamed_drawn, d.n_saturated);
  for (guint k = 0; k < d.n_saturated; ++k) {
    EXPECT_EQ(d.saturated[k].id, -1);
    EXPECT_GE(sides_drawn(f.out, image.cols, d.saturated[k], magenta), 7)
        << "saturated target " << k;
  }
  // The detections' own structure lists them too.
  GstStructure *s = gst_poscom_view_detections_to_structure(&d, 0);
  const GValue *arr = gst_structure_get_value(s, "saturated-targets");
  ASSERT_NE(arr, nullptr);
  EXPECT_EQ(gst_value_array_get_size(arr), d.n_saturated);
  gst_structure_free(s);
}

// One target alone with an unknown response is unidentified: in the meta
// with its ratio, outlined in orange, never named.
TEST(Detect, UnidentifiedTargetInTheMetaAndTheOverlay) {
  poscom::Scene scene = poscom::make_default_cell();
  scene.targets.resize(1);
  const cv::Mat image = poscom::render_view(scene, 0).image;
  OverlaidFrame f;
  detect_and_overlay(image, &f);
  const GstPoscomViewDetections &d = f.dets;
  EXPECT_EQ(d.n_targets, 0u);
  EXPECT_EQ(d.n_saturated, 0u);
  ASSERT_EQ(d.n_unidentified, 1u);
  EXPECT_EQ(d.unidentified[0].id, -1);
  // A linear camera: the measured ratio is the printed one.
  EXPECT_NEAR(d.unidentified[0].ratio, scene.targets[0].ratio, 0.01);
  EXPECT_EQ(f.unnamed_drawn, 1u);
  EXPECT_GE(sides_drawn(f.out, image.cols, d.unidentified[0], orange), 7);
}

// A response file (poscom-train --response-out) is the camera's response
// from the first frame: a video-mode camera's targets named right even
// with one target in view, where response=auto has no evidence yet.
TEST(Detect, ResponseFileNamesFromTheFirstFrame) {
  poscom::Scene scene = poscom::make_default_cell();
  scene.conditions.gamma = 0.45;
  scene.conditions.black_level = 8;
  scene.targets.resize(1);
  const poscom::RenderedView view = poscom::render_view(scene, 0);
  const std::string file = temp_dir("detect-response") + "/cam.json";
  poscom::ResponseFile rf;
  rf.response.gamma = 0.45;
  rf.response.black_level_dn = 8;
  poscom::save_response_file(rf, file);
  gst_setup();
  GstHarness *h =
      gst_harness_new_parse(("poscomdetect response-file=" + file).c_str());
  gst_harness_set_src_caps_str(
      h, gray_caps(view.image.cols, view.image.rows).c_str());
  ASSERT_EQ(gst_harness_push(h, buffer_from_mat(view.image, 0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_detection_meta(out);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->detections.n_targets, 1u);
  EXPECT_EQ(m->detections.targets[0].id, scene.targets[0].id);
  EXPECT_EQ(m->detections.n_unidentified, 0u);
  GstElement *e = gst_harness_find_element(h, "poscomdetect");
  gint mode = -1;
  g_object_get(e, "response", &mode, nullptr);
  EXPECT_EQ(mode, 1); // fixed
  gst_object_unref(e);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}
