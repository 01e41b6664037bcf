// Hardening of the elements: properties flipped from another thread while
// buffers flow (each frame sees one whole configuration), 1000 state cycles
// without memory growth, odd frames through poscomdetect (bounded results,
// worst time printed), corrupted detection metas that must not give a wrong
// pose (and the reason is counted), bad files naming file, field, problem
// (poscomlocate also with the thesis coefficient file), detections of
// another image size than the calibration's.
#include "locate_fixture.h"

#include "gst/poscom/poscom-bridge.h"
#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"
#include "poscom/stereo/dlt_model.h"
#include "poscom/stereo/locator.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <unistd.h>

using namespace poscom::test;

namespace {

// Before any test calls gst_init: live_buffers() needs the leaks tracer.
[[maybe_unused]] const bool kBufferTracer = (request_buffer_tracer(), true);

long rss_kb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

const Views &detections() { return default_views(); }

Eigen::Vector3d true_position_left(int id) {
  const poscom::Scene &s = default_pair().scene;
  for (const auto &t : s.targets)
    if (t.id == id)
      return s.cameras[0].T_cam_world * t.T_world_target.translation();
  return Eigen::Vector3d::Constant(1e9);
}

} // namespace

// ---------------------------------------------------------------------------
// Properties while PLAYING

// The catalog flips between "all thesis targets" and "only id 4" from another
// thread: every frame is one of the two answers, never a mixture.
TEST(Hardening, DetectCatalogFlipsOnFrameBoundaries) {
  Watchdog dog(120);
  const std::string dir = temp_dir("harden-catalog");
  const poscom::Catalog all = poscom::Catalog::thesis_default();
  const std::string only4 = dir + "/only4.json";
  poscom::save_catalog(poscom::Catalog({*all.find(4)}, "test"), only4);
  gst_setup();
  GstElement *det = gst_element_factory_make("poscomdetect", nullptr);
  // A one-id catalog can never fix an unknown response: gamma 1 given.
  gst_util_set_object_arg(G_OBJECT(det), "response", "fixed");
  GstHarness *h = gst_harness_new_with_element(det, "sink", "src");
  const auto &img = default_pair().left.image;
  gst_harness_set_src_caps_str(h, gray_caps(img.cols, img.rows).c_str());
  const size_t n_all = poscom::Detector(all).detect(img).targets.size();
  ASSERT_GT(n_all, 1u);
  std::atomic<bool> stop{false};
  std::atomic<int> flips{0};
  std::thread flipper([&] {
    while (!stop) {
      g_object_set(det, "catalog", (flips % 2) ? "" : only4.c_str(), nullptr);
      ++flips;
      g_usleep(3000);
    }
  });
  int seen_all = 0, seen_one = 0;
  for (int i = 0; i < 60; ++i) {
    ASSERT_EQ(gst_harness_push(h, buffer_from_mat(img, i * GST_MSECOND)),
              GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(h);
    auto *m = gst_buffer_get_poscom_detection_meta(out);
    ASSERT_NE(m, nullptr);
    if (m->detections.n_targets == 1u) {
      EXPECT_EQ(m->detections.targets[0].id, 4);
      ++seen_one;
    } else {
      EXPECT_EQ(m->detections.n_targets, n_all);
      ++seen_all;
    }
    gst_buffer_unref(out);
  }
  stop = true;
  flipper.join();
  printf("catalog flips %d: frames with all %d, with id 4 only %d\n",
         flips.load(), seen_all, seen_one);
  EXPECT_GT(flips.load(), 2);
  guint64 frames = 0;
  g_object_get(det, "frames", &frames, nullptr);
  EXPECT_EQ(frames, 60u);
  gst_harness_teardown(h);
  gst_object_unref(det);
}

// The tolerance flips between 0 and 50 ms while pairs 3 ms apart flow: each
// pair is within the tolerance of the moment, nothing hangs, and every
// input is either paired or counted as dropped.
TEST(Hardening, StereoToleranceFlipsWhilePairing) {
  Watchdog dog(120);
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomstereo", nullptr);
  g_object_set(e, "mode", 1 /* left */, nullptr);
  GstHarness *l = gst_harness_new_with_element(e, "sink_0", "src");
  GstHarness *r = gst_harness_new_with_element(e, "sink_1", nullptr);
  gst_harness_set_src_caps_str(l, gray_caps(32, 24).c_str());
  gst_harness_set_src_caps_str(r, gray_caps(32, 24).c_str());
  std::atomic<bool> stop{false};
  std::thread flipper([&] {
    for (int i = 0; !stop; ++i) {
      g_object_set(e, "tolerance", guint64(i % 2 ? 0 : 50 * GST_MSECOND),
                   nullptr);
      g_usleep(500);
    }
  });
  const int n = 400;
  const cv::Mat px(24, 32, CV_8UC1, cv::Scalar(9));
  for (int i = 0; i < n; ++i) {
    gst_harness_push(l, buffer_from_mat(px, i * 100 * GST_MSECOND));
    gst_harness_push(
        r, buffer_from_mat(px, i * 100 * GST_MSECOND + 3 * GST_MSECOND));
  }
  gst_harness_push_event(l, gst_event_new_eos());
  gst_harness_push_event(r, gst_event_new_eos());
  int pairs = 0;
  GstBuffer *b = nullptr;
  while (gst_harness_pull_until_eos(l, &b) && b) {
    auto *m = gst_buffer_get_poscom_stereo_meta(b);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->running_time_delta, -3 * GST_MSECOND);
    ++pairs;
    gst_buffer_unref(b);
  }
  stop = true;
  flipper.join();
  guint64 p = 0, dl = 0, dr = 0;
  g_object_get(e, "pairs", &p, "dropped-left", &dl, "dropped-right", &dr,
               nullptr);
  printf("tolerance flips: %d pairs, %" G_GUINT64_FORMAT
         " left and %" G_GUINT64_FORMAT " right dropped of %d\n",
         pairs, dl, dr, n);
  EXPECT_EQ(p, guint64(pairs));
  // A left frame is paired or dropped; a right frame dropped only when its
  // left partner went first (it is then older than the next left).
  EXPECT_EQ(p + dl, guint64(n));
  EXPECT_LE(dr, dl + 1);
  gst_harness_teardown(r);
  gst_harness_teardown(l);
  gst_object_unref(e);
}

// max-rms-mm flips between 1e-6 (nothing passes) and the default; the
// calibration is re-set (a rebuild) from a third thread. Each frame has all
// poses or none with the rms reason for every paired target.
TEST(Hardening, LocatePropertiesFlipWhilePlaying) {
  Watchdog dog(120);
  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e, "left-camera");
  std::atomic<bool> stop{false};
  std::thread flip_rms([&] {
    for (int i = 0; !stop; ++i) {
      g_object_set(e, "max-rms-mm", i % 2 ? 1e-6 : 3.0, nullptr);
      g_usleep(2000);
    }
  });
  std::thread flip_calib([&] {
    while (!stop) {
      g_object_set(e, "calibration", default_calibration().c_str(), nullptr);
      g_usleep(5000);
    }
  });
  int all = 0, none = 0;
  guint n_expected = 0;
  for (int i = 0; i < 80; ++i) {
    ASSERT_EQ(
        gst_harness_push(h, stereo_buffer(detections().left, detections().right,
                                          i * GST_MSECOND)),
        GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(h);
    auto *m = gst_buffer_get_poscom_pose_meta(out);
    ASSERT_NE(m, nullptr);
    if (m->n_poses == 0) {
      ++none;
      EXPECT_GT(gst_poscom_pose_meta_get_reason(m, "rms"), 0u);
    } else {
      ++all;
      if (n_expected == 0)
        n_expected = m->n_poses;
      EXPECT_EQ(m->n_poses, n_expected);
      EXPECT_EQ(gst_poscom_pose_meta_get_reason(m, "rms"), 0u);
    }
    gst_buffer_unref(out);
  }
  stop = true;
  flip_rms.join();
  flip_calib.join();
  printf("locate flips: %d frames with poses, %d without\n", all, none);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

// ---------------------------------------------------------------------------
// 1000 state cycles of the full chain

TEST(Hardening, ThousandStateCyclesWithoutGrowth) {
  Watchdog dog(600);
  gst_setup();
  const std::string calib = default_calibration();
  // Buffers other tests of this program still hold (their harnesses).
  const long baseline_buffers = live_buffers();
  ASSERT_GE(baseline_buffers, 0) << "leaks tracer not active";
  const std::string desc =
      "videotestsrc num-buffers=2 pattern=black ! "
      "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1 ! "
      "poscomdetect ! s.sink_0 "
      "videotestsrc num-buffers=2 pattern=black ! "
      "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1 ! "
      "poscomdetect view=right ! s.sink_1 "
      "poscomstereo name=s ! poscomlocate calibration=" +
      calib + " ! poscomjson ! fakesink";
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  ASSERT_NE(p, nullptr);
  auto cycle = [&] {
    ASSERT_NE(gst_element_set_state(p, GST_STATE_PLAYING),
              GST_STATE_CHANGE_FAILURE);
    ASSERT_EQ(gst_element_get_state(p, nullptr, nullptr, 10 * GST_SECOND),
              GST_STATE_CHANGE_SUCCESS);
    ASSERT_EQ(gst_element_set_state(p, GST_STATE_NULL),
              GST_STATE_CHANGE_SUCCESS);
  };
  for (int i = 0; i < 50; ++i) // warm-up: pools, caches, registry
    cycle();
  const long start_kb = rss_kb();
  const long start_buffers = live_buffers();
  const int cycles = 1000;
  for (int i = 0; i < cycles; ++i) {
    cycle();
    if (HasFatalFailure())
      return;
  }
  const long end_kb = rss_kb();
  const long end_buffers = live_buffers();
  GstBus *bus = gst_element_get_bus(p);
  EXPECT_EQ(bus_error(bus), "");
  gst_object_unref(bus);
  gst_object_unref(p);
  const long freed_buffers = live_buffers();
  printf("%d NULL->PLAYING->NULL cycles: RSS %ld kB -> %ld kB (%+ld kB); "
         "live GstBuffers %ld before, %ld -> %ld, %ld once the pipeline is "
         "freed\n",
         cycles, start_kb, end_kb, end_kb - start_kb, baseline_buffers,
         start_buffers, end_buffers, freed_buffers);
  // In NULL no pool holds a buffer: any alive beyond the baseline leaked.
  EXPECT_EQ(start_buffers, baseline_buffers);
  EXPECT_EQ(end_buffers, baseline_buffers);
  EXPECT_EQ(freed_buffers, baseline_buffers);
  // A leak of one 64x48 frame per cycle would be 3 MB; of one detector or
  // locator far more.
  if (kRssMeansLeak) {
    EXPECT_LT(end_kb - start_kb, 1024);
  }
}

// ---------------------------------------------------------------------------
// Odd frames through poscomdetect

namespace {

struct OddFrame {
  std::string name;
  cv::Mat image;
  const char *format;
  double white_level; // 0: element default
};

std::vector<OddFrame> odd_frames() {
  std::mt19937 rng(1234);
  std::vector<OddFrame> v;
  v.push_back({"1x1", cv::Mat(1, 1, CV_8UC1, cv::Scalar(128)), "GRAY8", 0});
  v.push_back({"2x3", cv::Mat(3, 2, CV_8UC1, cv::Scalar(255)), "GRAY8", 0});
  cv::Mat padded;
  cv::copyMakeBorder(default_pair().left.image(cv::Rect(0, 0, 641, 480)),
                     padded, 0, 0, 0, 0, cv::BORDER_CONSTANT);
  v.push_back({"641 wide (padded stride)", padded.clone(), "GRAY8", 0});
  v.push_back({"black", cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), "GRAY8", 0});
  v.push_back(
      {"saturated", cv::Mat(480, 640, CV_8UC1, cv::Scalar(255)), "GRAY8", 0});
  cv::Mat noise(480, 640, CV_8UC1);
  cv::randu(noise, 0, 256);
  v.push_back({"uniform noise", noise, "GRAY8", 0});
  cv::Mat stripes(480, 640, CV_8UC1);
  for (int y = 0; y < stripes.rows; ++y)
    for (int x = 0; x < stripes.cols; ++x)
      stripes.at<uchar>(y, x) = ((x / 10 + y / 40) % 2) ? 230 : 20;
  v.push_back({"stripe texture", stripes, "GRAY8", 0});
  cv::Mat checker(480, 640, CV_8UC1);
  for (int y = 0; y < checker.rows; ++y)
    for (int x = 0; x < checker.cols; ++x)
      checker.at<uchar>(y, x) = ((x / 8 + y / 8) % 2) ? 240 : 10;
  v.push_back({"fine checkerboard", checker, "GRAY8", 0});
  cv::Mat ten, twelve;
  default_pair().left.image.convertTo(ten, CV_16UC1, 1023.0 / 255.0);
  default_pair().left.image.convertTo(twelve, CV_16UC1, 4095.0 / 255.0);
  v.push_back({"10-bit in GRAY16", ten, "GRAY16_LE", 1023});
  v.push_back({"12-bit in GRAY16", twelve, "GRAY16_LE", 4095});
  cv::Mat noise16(480, 640, CV_16UC1);
  cv::randu(noise16, 0, 65536);
  v.push_back({"16-bit noise", noise16, "GRAY16_LE", 0});
  (void)rng;
  return v;
}

} // namespace

TEST(Hardening, OddFramesGiveEmptyOrCorrectResults) {
  Watchdog dog(300);
  gst_setup();
  const size_t n_truth = default_pair().left.truth.size();
  double worst_ms = 0;
  std::string worst_name;
  for (const OddFrame &f : odd_frames()) {
    GstElement *det = gst_element_factory_make("poscomdetect", nullptr);
    // A one-id catalog can never fix an unknown response: gamma 1 given.
    gst_util_set_object_arg(G_OBJECT(det), "response", "fixed");
    if (f.white_level > 0)
      g_object_set(det, "white-level", f.white_level, nullptr);
    GstHarness *h = gst_harness_new_with_element(det, "sink", "src");
    gst_harness_set_src_caps_str(
        h, gray_caps(f.image.cols, f.image.rows, f.format).c_str());
    double frame_worst_ms = 0;
    guint n_targets = 0;
    std::set<int> ids;
    for (int rep = 0; rep < 1; ++rep) { // one: the slow cases are slow
      const auto t0 = std::chrono::steady_clock::now();
      ASSERT_EQ(gst_harness_push(h, buffer_from_mat(f.image, rep)), GST_FLOW_OK)
          << f.name;
      GstBuffer *out = gst_harness_pull(h);
      const double ms = std::chrono::duration<double, std::milli>(
                            std::chrono::steady_clock::now() - t0)
                            .count();
      frame_worst_ms = std::max(frame_worst_ms, ms);
      ASSERT_NE(out, nullptr) << f.name;
      auto *m = gst_buffer_get_poscom_detection_meta(out);
      ASSERT_NE(m, nullptr) << f.name;
      EXPECT_EQ(m->detections.width, f.image.cols);
      n_targets = m->detections.n_targets;
      for (guint k = 0; k < n_targets; ++k)
        ids.insert(m->detections.targets[k].id);
      gst_buffer_unref(out);
    }
    printf("%-26s %dx%d %-9s: %u targets, worst %.2f ms\n", f.name.c_str(),
           f.image.cols, f.image.rows, f.format, n_targets, frame_worst_ms);
    if (frame_worst_ms > worst_ms)
      worst_ms = frame_worst_ms, worst_name = f.name;
    const bool real = f.name.rfind("641", 0) == 0 ||
                      f.name.find("-bit in") != std::string::npos;
    if (real) {
      // The rendered cell: every id found is a true one.
      std::set<int> truth;
      for (const auto &t : default_pair().left.truth)
        truth.insert(t.id);
      for (int id : ids)
        EXPECT_TRUE(truth.count(id)) << f.name << ": false id " << id;
      if (f.name.find("-bit in") != std::string::npos) {
        EXPECT_EQ(n_targets, n_truth) << f.name;
      }
    } else {
      EXPECT_EQ(n_targets, 0u) << f.name;
    }
    gst_harness_teardown(h);
    gst_object_unref(det);
  }
  printf("worst per-frame time: %.2f ms (%s)\n", worst_ms, worst_name.c_str());
}

// ---------------------------------------------------------------------------
// Poses only when they pass the checks

namespace {

// Runs one corrupted frame; the pose of `id` must be absent (with one of
// the check reasons counted in the meta, its JSON line and the element's
// counters) or within 2 mm of the truth.
void expect_no_wrong_pose(const poscom::ViewDetections &left,
                          const poscom::ViewDetections &right, int id,
                          const char *what) {
  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e, "left-camera");
  ASSERT_EQ(gst_harness_push(h, stereo_buffer(left, right, 0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  bool posed = false;
  for (guint k = 0; k < m->n_poses; ++k) {
    if (m->poses[k].id != id)
      continue;
    posed = true;
    const Eigen::Vector3d p(m->poses[k].position_mm[0],
                            m->poses[k].position_mm[1],
                            m->poses[k].position_mm[2]);
    const double err = (p - true_position_left(id)).norm();
    printf("%s: id %d published, %.3f mm from truth (rms %.3f mm, "
           "reprojection %.3f px)\n",
           what, id, err, m->poses[k].rms_mm, m->poses[k].reprojection_px);
    EXPECT_LT(err, 2.0) << what;
  }
  guint64 rejected = 0, unmatched = 0;
  g_object_get(e, "rejected", &rejected, "unmatched", &unmatched, nullptr);
  if (!posed) {
    std::string reasons;
    guint checks = 0;
    for (guint k = 0; k < m->n_reasons; ++k) {
      reasons += std::string(" ") + m->reasons[k].reason + "=" +
                 std::to_string(m->reasons[k].count);
      bool check = strcmp(m->reasons[k].reason, "unmatched-left") == 0;
      for (int r = 0; r < poscom::kLocateRejectionCount; ++r)
        check =
            check || strcmp(m->reasons[k].reason,
                            poscom::to_string(poscom::LocateRejection(r))) == 0;
      if (check)
        checks += m->reasons[k].count;
    }
    printf("%s: id %d withheld:%s\n", what, id, reasons.c_str());
    EXPECT_GE(checks, 1u) << what << ":" << reasons;
    EXPECT_GE(rejected + unmatched, 1u) << what;
    gchar *json = gst_poscom_pose_meta_to_json(m, 0);
    EXPECT_NE(strstr(json, "\"reasons\""), nullptr) << json;
    g_free(json);
  }
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

} // namespace

TEST(Hardening, VertexMovedInOneViewGivesNoWrongPose) {
  const Views &v = detections();
  ASSERT_FALSE(v.right.targets.empty());
  for (size_t k = 0; k < v.right.targets.size(); ++k) {
    poscom::ViewDetections right = v.right;
    right.targets[k].vertices_px[2].x() += 5.0;
    const int id = right.targets[k].id;
    expect_no_wrong_pose(v.left, right, id, "vertex 2 moved 5 px right view");
  }
}

TEST(Hardening, SwappedLabellingGivesNoWrongPose) {
  const Views &v = detections();
  for (size_t k = 0; k < v.right.targets.size(); ++k) {
    poscom::ViewDetections right = v.right;
    auto &t = right.targets[k];
    std::swap(t.vertices_px[0], t.vertices_px[1]);
    expect_no_wrong_pose(v.left, right, t.id, "vertices 0/1 swapped");
  }
}

TEST(Hardening, DisagreeingIdsGiveNoPose) {
  const Views &v = detections();
  ASSERT_GE(v.right.targets.size(), 2u);
  poscom::ViewDetections right = v.right;
  const int id = right.targets[0].id;
  right.targets[0].id = right.targets[1].id; // two of one id on the right
  expect_no_wrong_pose(v.left, right, id, "right id replaced");
}

// ---------------------------------------------------------------------------
// Bad files: the state change fails, the message names file, field, problem

namespace {

std::string read_text(const std::string &path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::string replaced(std::string text, const std::string &from,
                     const std::string &to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos)
    text.replace(at, from.size(), to);
  return text;
}

// The error of READY->PAUSED (or of the first caps) for one element line.
std::string state_change_error(const std::string &element_line) {
  const std::string desc = "videotestsrc num-buffers=1 ! "
                           "video/x-raw,format=GRAY8,width=64,height=48 ! " +
                           element_line + " ! fakesink";
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  EXPECT_NE(p, nullptr);
  if (!p)
    return "";
  const GstStateChangeReturn r = gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  std::string err;
  if (r != GST_STATE_CHANGE_FAILURE) {
    GstMessage *m = gst_bus_timed_pop_filtered(
        bus, 10 * GST_SECOND,
        GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
    if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      err = e->message;
      g_error_free(e);
    }
    if (m)
      gst_message_unref(m);
  } else {
    err = bus_error(bus);
  }
  gst_object_unref(bus);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);
  return err;
}

} // namespace

TEST(Hardening, BadFilesNameFileFieldAndProblem) {
  Watchdog dog(120);
  gst_setup();
  const std::string dir = temp_dir("harden-bad");
  const std::string good = read_text(default_calibration());
  ASSERT_FALSE(good.empty());
  struct Case {
    std::string name, text, element, field;
  };
  const std::string k1_data = good.substr(good.find("data:", good.find("K1")));
  const std::string k1_row = k1_data.substr(0, k1_data.find("]") + 1);
  const std::string r_data = good.substr(good.find("data:", good.find("\nR:")));
  const std::string r_row = r_data.substr(0, r_data.find("]") + 1);
  const std::vector<Case> calib_cases = {
      {"truncated.yml", good.substr(0, good.size() * 2 / 5), "", ""},
      {"nan.yml", replaced(good, "1500.", ".nan"), "", "K1"},
      {"inf.yml", replaced(good, "1500.", ".inf"), "", "K1"},
      {"singular.yml",
       replaced(good, k1_row, "data: [ 0., 0., 0., 0., 0., 0., 0., 0., 0. ]"),
       "", "K1"},
      {"type.yml", replaced(good, "image_width: 1280", "image_width: wide"), "",
       "image_width"},
      {"notrotation.yml",
       replaced(good, r_row, "data: [ 2., 0., 0., 0., 2., 0., 0., 0., 2. ]"),
       "", "R"},
  };
  for (const Case &c : calib_cases) {
    const std::string path = dir + "/" + c.name;
    std::ofstream(path) << c.text;
    for (const char *element : {"poscomdetect", "poscomlocate"}) {
      const std::string err =
          state_change_error(std::string(element) + " calibration=" + path);
      printf("%s %s: %s\n", element, c.name.c_str(), err.c_str());
      EXPECT_NE(err.find(path), std::string::npos) << element << ": " << err;
      if (!c.field.empty()) {
        EXPECT_NE(err.find(c.field + ":"), std::string::npos)
            << element << ": " << err;
      }
    }
  }
  // A good calibration of 1280x1024 on a 64x48 stream.
  const std::string err =
      state_change_error("poscomdetect calibration=" + default_calibration());
  printf("poscomdetect size mismatch: %s\n", err.c_str());
  EXPECT_NE(err.find(default_calibration()), std::string::npos) << err;
  EXPECT_NE(err.find("image_width"), std::string::npos) << err;
  EXPECT_NE(err.find("64x48"), std::string::npos) << err;

  const std::vector<Case> catalog_cases = {
      {"truncated.json", "{ \"poscom_catalog\": 1, \"targets\": [ { \"id\": 1,",
       "", ""},
      {"type.json",
       "{ \"poscom_catalog\": 1, \"targets\": [ { \"id\": 1, \"ratio\": "
       "\"dark\", \"tolerance\": 0.03 } ] }",
       "", "ratio"},
      {"range.json",
       "{ \"poscom_catalog\": 1, \"targets\": [ { \"id\": 1, \"ratio\": "
       "-0.5, \"tolerance\": 0.03 } ] }",
       "", "ratio"},
      {"huge.json",
       "{ \"poscom_catalog\": 1, \"targets\": [ { \"id\": 1, \"ratio\": "
       "0.2, \"tolerance\": 1e999 } ] }",
       "", "overflow"}, // the parser stops before the field
  };
  for (const Case &c : catalog_cases) {
    const std::string path = dir + "/" + c.name;
    std::ofstream(path) << c.text;
    for (const std::string &element :
         {std::string("poscomdetect"),
          "poscomlocate calibration=" + default_calibration()}) {
      const std::string e2 = state_change_error(element + " catalog=" + path);
      printf("%s %s: %s\n", element.substr(0, 12).c_str(), c.name.c_str(),
             e2.c_str());
      EXPECT_NE(e2.find(path), std::string::npos) << e2;
      if (!c.field.empty()) {
        EXPECT_NE(e2.find(c.field), std::string::npos) << e2;
      }
    }
  }
  const std::string map = dir + "/map.json";
  std::ofstream(map) << "{ \"poscom_world_map\": 1, \"targets\": [";
  const std::string e3 =
      state_change_error("poscomlocate calibration=" + default_calibration() +
                         " world-map=" + map);
  printf("poscomlocate truncated map: %s\n", e3.c_str());
  EXPECT_NE(e3.find(map), std::string::npos) << e3;
}

// ---------------------------------------------------------------------------
// poscomlocate with a thesis coefficient file (appendix C layout)

namespace {

// The default rig as a thesis coefficient file: each camera's projection as
// DLT parameters on normalised coordinates, lens terms zero.
std::string thesis_file_of_default_rig() {
  const auto rig = poscom::load_stereo_calibration(default_calibration());
  poscom::DltStereo d;
  d.image_width = rig->image_width();
  d.image_height = rig->image_height();
  d.world_offset_mm = {0, 0, 1000};
  d.world_scale_mm = {500, 500, 500};
  for (int v = 0; v < 2; ++v) {
    poscom::DltCamera &c = d.cam[v];
    c.pixel_offset_px = {0.5 * d.image_width, 0.5 * d.image_height};
    c.pixel_scale_px = c.pixel_offset_px;
    c.a = poscom::dlt_parameters(c.pixel_denormalisation().inverse() *
                                 rig->projection_matrix(v) *
                                 d.world_normalisation().inverse());
  }
  return poscom::thesis_coefficients_text(d);
}

// NULL -> READY -> PAUSED of a lone poscomlocate with this calibration:
// "" when it succeeds, else the error message posted on the bus (none
// posted is an error too).
std::string locate_start_error(const std::string &calibration) {
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomlocate", nullptr);
  g_object_set(e, "calibration", calibration.c_str(), nullptr);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  std::string err;
  if (gst_element_set_state(e, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE) {
    err = bus_error(bus);
    if (err.empty())
      err = "state change failed without an error message";
  }
  gst_element_set_state(e, GST_STATE_NULL);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_object_unref(e);
  return err;
}

// Text with row `row` (0-based line) replaced.
std::string with_row(const std::string &text, int row, const std::string &to) {
  std::istringstream in(text);
  std::string line, out;
  for (int i = 0; std::getline(in, line); ++i)
    out += (i == row ? to : line) + "\n";
  return out;
}

} // namespace

TEST(Hardening, BadThesisCoefficientFileFailsLocateStart) {
  Watchdog dog(120);
  const std::string dir = temp_dir("harden-thesis");
  const std::string good = thesis_file_of_default_rig();
  const std::string good_path = dir + "/cmmcoefs.txt";
  std::ofstream(good_path) << good;
  // The good file starts, and the element's poses are the library's with
  // the same file (not the truth: the rig has lens distortion, which this
  // file's lens terms, all zero, do not model).
  ASSERT_EQ(locate_start_error(good_path), "");
  {
    gst_setup();
    GstElement *e = gst_element_factory_make("poscomlocate", nullptr);
    g_object_set(e, "calibration", good_path.c_str(), "reference",
                 "left-camera", nullptr);
    GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
    const auto &img = default_pair().left.image;
    gst_harness_set_src_caps_str(h, gray_caps(img.cols, img.rows).c_str());
    ASSERT_EQ(gst_harness_push(
                  h, stereo_buffer(detections().left, detections().right, 0)),
              GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(h);
    auto *m = gst_buffer_get_poscom_pose_meta(out);
    ASSERT_NE(m, nullptr);
    poscom::LocatorOptions lo;
    lo.reference = "left-camera";
    const poscom::Locator loc(poscom::load_stereo_calibration(good_path),
                              poscom::Catalog::thesis_default(), lo);
    const poscom::FramePoses lib =
        loc.locate(detections().left, detections().right);
    ASSERT_GE(lib.targets.size(), 1u);
    ASSERT_EQ(m->n_poses, lib.targets.size());
    for (guint k = 0; k < m->n_poses; ++k) {
      EXPECT_EQ(m->poses[k].id, lib.targets[k].id);
      for (int i = 0; i < 3; ++i)
        EXPECT_EQ(m->poses[k].position_mm[i], lib.targets[k].position_mm()(i));
    }
    printf("thesis coefficient file: %u poses, as the library\n", m->n_poses);
    gst_buffer_unref(out);
    gst_harness_teardown(h);
    gst_object_unref(e);
  }
  std::string zeros;
  for (int i = 0; i < 11; ++i)
    zeros += i ? " 0" : "0";
  struct Case {
    const char *name;
    std::string text, problem;
  };
  const std::vector<Case> cases = {
      {"truncated.txt", good.substr(0, good.size() / 2), "file ends"},
      {"empty.txt", "", "row 0"},
      {"nan.txt", with_row(good, 1, "nan" + zeros.substr(1)),
       "row 1: 'nan' is not a finite number"},
      {"inf.txt", with_row(good, 6, "1e999" + zeros.substr(1)),
       "row 6: '1e999' is not a finite number"},
      {"singular.txt", with_row(good, 1, zeros), "degenerate"},
      {"zero_scale.txt", with_row(good, 4, "247 0"), "zero scale"},
      {"extra.txt", good + "1 2 3\n", "unexpected data"},
      {"huge_size.txt", with_row(good, 0, "1e12 1024 0 0 0 3"),
       "image size out of range"},
  };
  for (const Case &c : cases) {
    const std::string path = dir + "/" + c.name;
    std::ofstream(path) << c.text;
    const std::string err = locate_start_error(path);
    printf("poscomlocate %s: %s\n", c.name, err.c_str());
    EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    EXPECT_NE(err.find(c.problem), std::string::npos) << c.name << ": " << err;
  }
}

// Detections of 640x512 views against the 1280x1024 calibration: no pose,
// the reason counted in the meta and in "rejected".
TEST(Hardening, LocateImageSizeMismatchGivesNoPose) {
  Watchdog dog(60);
  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e, "left-camera");
  auto l = poscom::gstbridge::to_c_targets(detections().left);
  auto r = poscom::gstbridge::to_c_targets(detections().right);
  ASSERT_FALSE(l.empty());
  GstBuffer *buf = buffer_from_mat(default_pair().left.image, 0);
  GstPoscomViewDetections lv{GST_POSCOM_VIEW_LEFT,
                             640,
                             512,
                             guint(l.size()),
                             l.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  GstPoscomViewDetections rv{GST_POSCOM_VIEW_RIGHT,
                             640,
                             512,
                             guint(r.size()),
                             r.data(),
                             0,
                             nullptr,
                             0,
                             nullptr};
  gst_buffer_add_poscom_stereo_meta(buf, 0, &lv, &rv, 0, 0, 0, nullptr, 0,
                                    FALSE);
  ASSERT_EQ(gst_harness_push(h, buf), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->n_poses, 0u);
  guint mismatch = 0;
  for (guint k = 0; k < m->n_reasons; ++k)
    if (strcmp(m->reasons[k].reason, "image-size-mismatch") == 0)
      mismatch += m->reasons[k].count;
  EXPECT_EQ(mismatch, 1u);
  guint64 rejected = 0, located = 0;
  g_object_get(e, "rejected", &rejected, "located", &located, nullptr);
  EXPECT_EQ(rejected, 1u);
  EXPECT_EQ(located, 0u);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);
}
