// poscomlocate: poses equal the library's on the same detections, error
// against the rendered truth, messages, reference, reasons, bad files.
#include "locate_fixture.h"

#include "poscom/core/facing_pose.h"
#include "poscom/stereo/locator.h"
#include "stereo/stereo_fixtures.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

using namespace poscom::test;

namespace {

const Views &detections() { return default_views(); }

GstBuffer *stereo_buffer(GstClockTime pts) {
  return poscom::test::stereo_buffer(detections().left, detections().right, pts,
                                     3);
}

Eigen::Vector3d true_position(int id, const std::string &reference) {
  const poscom::Scene &s = default_pair().scene;
  for (const auto &t : s.targets) {
    if (t.id != id)
      continue;
    const Eigen::Vector3d p = t.T_world_target.translation();
    return reference == "world" ? p : s.cameras[0].T_cam_world * p;
  }
  return Eigen::Vector3d::Constant(1e9);
}

} // namespace

TEST(Locate, PosesEqualTheLibraryAndTheTruth) {
  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  ASSERT_EQ(gst_harness_push(h, stereo_buffer(0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->frame, 3u);
  const poscom::Locator loc(
      poscom::load_stereo_calibration(default_calibration()),
      poscom::Catalog::thesis_default());
  const poscom::FramePoses lib =
      loc.locate(detections().left, detections().right);
  EXPECT_EQ(std::string(m->reference), lib.reference);
  ASSERT_EQ(m->n_poses, lib.targets.size());
  ASSERT_GE(m->n_poses, 5u);
  double sum_sq = 0, worst = 0;
  for (guint k = 0; k < m->n_poses; ++k) {
    const GstPoscomPose &p = m->poses[k];
    EXPECT_EQ(p.id, lib.targets[k].id);
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(p.position_mm[i], lib.targets[k].position_mm()(i));
    EXPECT_EQ(p.rms_mm, lib.targets[k].rms_mm);
    const double e_mm =
        (Eigen::Vector3d(p.position_mm[0], p.position_mm[1], p.position_mm[2]) -
         true_position(p.id, m->reference))
            .norm();
    EXPECT_LT(e_mm, 0.5) << "id " << p.id;
    sum_sq += e_mm * e_mm;
    worst = std::max(worst, e_mm);
  }
  std::printf("[ figures  ] %u poses, position error RMS %.4f mm, worst "
              "%.4f mm (reference %s)\n",
              m->n_poses, std::sqrt(sum_sq / m->n_poses), worst, m->reference);
  GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT);
  ASSERT_NE(msg, nullptr);
  const GstStructure *s = gst_message_get_structure(msg);
  EXPECT_TRUE(gst_structure_has_name(s, "poscom-pose"));
  EXPECT_EQ(gst_value_array_get_size(gst_structure_get_value(s, "targets")),
            m->n_poses);
  gst_message_unref(msg);
  guint64 located = 0;
  g_object_get(e, "located", &located, nullptr);
  EXPECT_EQ(located, m->n_poses);
  gst_buffer_unref(out);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

TEST(Locate, ReferenceTargetAndReasons) {
  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e, "4");
  ASSERT_EQ(gst_harness_push(h, stereo_buffer(0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_STREQ(m->reference, "target:4");
  for (guint k = 0; k < m->n_poses; ++k)
    if (m->poses[k].id == 4) {
      EXPECT_NEAR(m->poses[k].position_mm[0], 0.0, 1e-6);
    }
  gst_buffer_unref(out);
  // A buffer without a stereo meta: no poses, and the reason says why.
  const auto &img = default_pair().left.image;
  ASSERT_EQ(gst_harness_push(h, buffer_from_mat(img, GST_SECOND)), GST_FLOW_OK);
  out = gst_harness_pull(h);
  m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->n_poses, 0u);
  EXPECT_EQ(gst_poscom_pose_meta_get_reason(m, "no-stereo-meta"), 1u);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

// The rig's name reaches the meta, its structure and the pose line; it
// survives a copy of the buffer's metas.
TEST(Locate, RigNameInMetaAndLine) {
  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e);
  g_object_set(e, "rig", "cell-3", nullptr);
  ASSERT_EQ(gst_harness_push(h, stereo_buffer(0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  GstBuffer *copy = gst_buffer_copy(out);
  for (GstBuffer *b : {out, copy}) {
    auto *m = gst_buffer_get_poscom_pose_meta(b);
    ASSERT_NE(m, nullptr);
    EXPECT_STREQ(m->rig, "cell-3");
    gchar *line = gst_poscom_pose_meta_to_json(m, 0);
    EXPECT_EQ(nlohmann::json::parse(line).at("rig"), "cell-3") << line;
    g_free(line);
    GstStructure *st = gst_poscom_pose_meta_to_structure(m);
    EXPECT_STREQ(gst_structure_get_string(st, "rig"), "cell-3");
    gst_structure_free(st);
  }
  gst_buffer_unref(copy);
  gst_buffer_unref(out);
  // Unset: null in the line.
  g_object_set(e, "rig", nullptr, nullptr);
  ASSERT_EQ(gst_harness_push(h, stereo_buffer(GST_SECOND)), GST_FLOW_OK);
  out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->rig, nullptr);
  gchar *line = gst_poscom_pose_meta_to_json(m, 0);
  EXPECT_TRUE(nlohmann::json::parse(line).at("rig").is_null()) << line;
  g_free(line);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

// Every reason of the Locator reaches the meta and the "rejected" count:
// one detection with a NaN vertex (invalid-detection, before pairing) and
// one right-view vertex moved 5 px across the target (one of the fit
// checks), counted as the library counts them on the same detections.
TEST(Locate, EveryLocatorReasonIsCounted) {
  Views v = detections();
  ASSERT_GE(v.left.targets.size(), 2u);
  v.left.targets[0].vertices_px[3].x() = std::nan("");
  const int moved_id = v.left.targets[1].id;
  for (auto &t : v.right.targets)
    if (t.id == moved_id)
      t.vertices_px[2].x() += 5.0;
  const poscom::Locator loc(
      poscom::load_stereo_calibration(default_calibration()),
      poscom::Catalog::thesis_default());
  poscom::LocateStats lib;
  loc.locate(v.left, v.right, &lib);
  EXPECT_EQ(lib.rejected(poscom::LocateRejection::kInvalidDetection), 1);
  EXPECT_EQ(lib.rejected(poscom::LocateRejection::kTriangulationResidual) +
                lib.rejected(poscom::LocateRejection::kVertexReprojection) +
                lib.rejected(poscom::LocateRejection::kRms) +
                lib.rejected(poscom::LocateRejection::kReprojection),
            1);

  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e);
  ASSERT_EQ(gst_harness_push(h, stereo_buffer(v.left, v.right, 0)),
            GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  std::string reasons;
  for (int r = 0; r < poscom::kLocateRejectionCount; ++r) {
    const char *name = poscom::to_string(poscom::LocateRejection(r));
    EXPECT_EQ(gst_poscom_pose_meta_get_reason(m, name),
              guint(lib.rejections[r]))
        << name;
    if (lib.rejections[r])
      reasons += std::string(" ") + name;
  }
  guint64 rejected = 0;
  g_object_get(e, "rejected", &rejected, nullptr);
  EXPECT_EQ(rejected, 2u);
  EXPECT_EQ(rejected, guint64(lib.rejected_total()));
  std::printf("[ figures  ] rejected %" G_GUINT64_FORMAT ":%s\n", rejected,
              reasons.c_str());
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);
}

// An eye-to-hand result of poscom-handeye: the poses come out in the robot
// base, each the rig-frame pose moved by T_base_rig; an eye-in-hand result
// is refused.
TEST(Locate, HandEyeResultGivesPosesInTheBase) {
  const std::string dir = temp_dir("locate-handeye");
  const Eigen::Isometry3d T_base_rig =
      Eigen::Translation3d(30, -1420, 420) *
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.9, -0.4).normalized());
  auto write = [&](const std::string &path, const char *setup) {
    FILE *f = std::fopen(path.c_str(), "w");
    std::fprintf(f, "{\"setup\": \"%s\", \"rig_frame\": \"world\", ", setup);
    const char *y =
        std::string(setup) == "eye-to-hand" ? "T_base_rig" : "T_base_target";
    const char *x = std::string(setup) == "eye-to-hand" ? "T_flange_target"
                                                        : "T_flange_rig";
    std::fprintf(f, "\"%s\": [", y);
    for (int r = 0; r < 4; ++r)
      std::fprintf(f, "%s[%.12f, %.12f, %.12f, %.12f]", r ? ", " : "",
                   T_base_rig(r, 0), T_base_rig(r, 1), T_base_rig(r, 2),
                   T_base_rig(r, 3));
    std::fprintf(f, "], \"%s\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}\n",
                 x);
    std::fclose(f);
  };
  write(dir + "/e2h.json", "eye-to-hand");
  write(dir + "/eih.json", "eye-in-hand");
  GstElement *e = nullptr;
  GstHarness *h = locate_harness(&e);
  gst_harness_play(h); // nothing yet: the harness started without handeye
  gst_element_set_state(e, GST_STATE_NULL);
  g_object_set(e, "handeye", (dir + "/e2h.json").c_str(), nullptr);
  gst_element_set_state(e, GST_STATE_PLAYING);
  ASSERT_EQ(gst_harness_push(h, stereo_buffer(0)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_STREQ(m->reference, "base");
  ASSERT_GE(m->n_poses, 5u);
  double worst = 0;
  for (guint k = 0; k < m->n_poses; ++k) {
    const GstPoscomPose &p = m->poses[k];
    // The half-turn rule was applied in the rig frame, and says so.
    EXPECT_NE(std::string(p.symmetry).find("(in world)"), std::string::npos)
        << p.symmetry;
    const Eigen::Vector3d want = T_base_rig * true_position(p.id, "world");
    worst = std::max(worst, (Eigen::Vector3d(p.position_mm[0], p.position_mm[1],
                                             p.position_mm[2]) -
                             want)
                                .norm());
  }
  EXPECT_LT(worst, 0.5);
  std::printf(
      "[ figures  ] %u poses in the base, worst %.4f mm from T_base_rig "
      "* truth\n",
      m->n_poses, worst);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);

  const std::string desc = "videotestsrc num-buffers=1 ! poscomlocate "
                           "calibration=" +
                           default_calibration() + " handeye=" + dir +
                           "/eih.json ! fakesink";
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(gst_element_set_state(p, GST_STATE_PAUSED),
            GST_STATE_CHANGE_FAILURE);
  GstBus *bus = gst_element_get_bus(p);
  EXPECT_NE(bus_error(bus).find("eye-in-hand"), std::string::npos);
  gst_object_unref(bus);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);
}

TEST(Locate, BadFilesFailTheStateChange) {
  gst_setup();
  const std::string dir = temp_dir("locate-bad");
  struct Case {
    std::string props, expect;
  } cases[] = {
      {"", "calibration"},
      {"calibration=" + dir + "/missing.yml", dir + "/missing.yml"},
      {"calibration=" + default_calibration() + " world-map=" + dir +
           "/nomap.json",
       dir + "/nomap.json"},
      {"calibration=" + default_calibration() + " reference=elsewhere",
       "elsewhere"},
      {"calibration=" + default_calibration() + " rig=cell/3",
       "rig name 'cell/3' may hold letters, digits"},
      {"calibration=" + default_calibration() + " reference=base",
       "needs the handeye property"},
      {"calibration=" + default_calibration() + " handeye=" + dir +
           "/nohandeye.json",
       dir + "/nohandeye.json"},
  };
  for (const Case &c : cases) {
    const std::string desc =
        "videotestsrc num-buffers=1 ! poscomlocate " + c.props + " ! fakesink";
    GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(gst_element_set_state(p, GST_STATE_PAUSED),
              GST_STATE_CHANGE_FAILURE)
        << c.props;
    GstBus *bus = gst_element_get_bus(p);
    const std::string err = bus_error(bus);
    EXPECT_NE(err.find(c.expect), std::string::npos) << err;
    gst_object_unref(bus);
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
  }
}

// A target turning 10 deg per frame in its plane (and tilting) over a full
// turn: with `continuity` (the default) each published rotation differs
// from the previous one by the true motion and says "continued:<rule>";
// without it the rule turns the pose by 180 deg twice a turn.
TEST(Locate, ContinuityFollowsATurningTarget) {
  const auto model = poscom::load_stereo_calibration(default_calibration());
  auto truth = [](int k) {
    return poscom::facing_pose({60, -20, 1000}, 10.0 * k,
                               15 * std::sin(k * M_PI / 18), 0);
  };
  for (const bool continuity : {true, false}) {
    GstElement *e = nullptr;
    GstHarness *h = locate_harness(&e);
    g_object_set(e, "continuity", continuity, nullptr);
    int jumps = 0, continued = 0, poses = 0;
    double worst_deg = 0;
    std::optional<Eigen::Matrix3d> prev;
    for (int k = 0; k < 37; ++k) {
      poscom::ViewDetections l, r;
      l.targets = {poscom::test::projected_detection(*model, 0, 4, truth(k))};
      r.targets = {poscom::test::projected_detection(*model, 1, 4, truth(k),
                                                     k % 2 == 1)};
      ASSERT_EQ(gst_harness_push(
                    h, stereo_buffer(l, r, k * GST_MSECOND * 33, guint64(k))),
                GST_FLOW_OK);
      GstBuffer *out = gst_harness_pull(h);
      auto *m = gst_buffer_get_poscom_pose_meta(out);
      ASSERT_NE(m, nullptr);
      ASSERT_EQ(m->n_poses, 1u);
      const GstPoscomPose &p = m->poses[0];
      ++poses;
      continued += std::string(p.symmetry).rfind("continued:", 0) == 0;
      Eigen::Matrix3d R;
      for (int i = 0; i < 9; ++i)
        R(i / 3, i % 3) = p.rotation[i];
      if (prev) {
        const double change =
            Eigen::AngleAxisd(prev->transpose() * R).angle() * 180 / M_PI;
        const double want =
            Eigen::AngleAxisd(truth(k - 1).linear().transpose() *
                              truth(k).linear())
                .angle() *
            180 / M_PI;
        worst_deg = std::max(worst_deg, std::abs(change - want));
        jumps += std::abs(change - want) > 0.1;
      }
      prev = R;
      gst_buffer_unref(out);
    }
    std::printf("[ figures  ] continuity %s: %d poses, %d continued, %d "
                "jumps, worst %.4f deg\n",
                continuity ? "on" : "off", poses, continued, jumps, worst_deg);
    if (continuity) {
      EXPECT_EQ(jumps, 0);
      EXPECT_LT(worst_deg, 0.1);
      EXPECT_EQ(continued, poses - 1);
    } else {
      EXPECT_GE(jumps, 2);
      EXPECT_EQ(continued, 0);
    }
    gst_harness_teardown(h);
  }
}

// The symmetry mark reaches poscomlocate through the detection meta: with a
// marked catalog, poses whose mark one view read say "marked" and equal the
// library's.
TEST(Locate, MarkedTargetsThroughTheMeta) {
  std::vector<poscom::CatalogEntry> entries =
      poscom::Catalog::thesis_default().entries();
  for (auto &en : entries)
    en.geometry.mark = en.geometry.default_mark();
  const poscom::Catalog marked(entries, "marked");
  const std::string path = temp_dir("locate-mark") + "/marked.json";
  poscom::save_catalog(marked, path);
  Views v = detections();
  for (auto &t : v.left.targets)
    t.mark = poscom::MarkState::kFound;
  for (auto &t : v.right.targets)
    t.mark = poscom::MarkState::kHidden;
  gst_setup();
  GstElement *e = gst_element_factory_make("poscomlocate", nullptr);
  g_object_set(e, "calibration", default_calibration().c_str(), "catalog",
               path.c_str(), nullptr);
  GstHarness *h = gst_harness_new_with_element(e, "sink", "src");
  const auto &img = default_pair().left.image;
  gst_harness_set_src_caps_str(h, gray_caps(img.cols, img.rows).c_str());
  ASSERT_EQ(
      gst_harness_push(h, poscom::test::stereo_buffer(v.left, v.right, 0, 3)),
      GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  auto *m = gst_buffer_get_poscom_pose_meta(out);
  ASSERT_NE(m, nullptr);
  const poscom::Locator loc(
      poscom::load_stereo_calibration(default_calibration()), marked);
  const poscom::FramePoses lib = loc.locate(v.left, v.right);
  ASSERT_EQ(m->n_poses, lib.targets.size());
  ASSERT_GE(m->n_poses, 5u);
  for (guint k = 0; k < m->n_poses; ++k) {
    EXPECT_STREQ(m->poses[k].symmetry, "marked");
    EXPECT_EQ(lib.targets[k].symmetry, "marked");
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(m->poses[k].position_mm[i], lib.targets[k].position_mm()(i));
  }
  gst_buffer_unref(out);
  gst_harness_teardown(h);
  gst_object_unref(e);
}
