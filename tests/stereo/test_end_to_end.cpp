// End to end on rendered stereo frames of the default cell (1 m, baseline
// 300 mm, f ~1500 px): renderer -> detector -> stereo matching -> pose.
#include "poscom/core/json_lines.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/collect.h"
#include "poscom/stereo/dlt_calibration.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pinhole_calibration.h"
#include "poscom/stereo/pinhole_model.h"
#include "true_model.h"

#include <array>
#include <chrono>
#include <cstdio>
#include <gtest/gtest.h>
#include <random>

using namespace poscom;
using poscom::test::true_model;

namespace {

const RenderTarget *truth_of(const Scene &s, int id) {
  for (const auto &t : s.targets)
    if (t.id == id)
      return &t;
  return nullptr;
}

// Angle between two orientations modulo the target's half turn (deg).
double angle_mod_half_turn_deg(const Eigen::Matrix3d &a,
                               const Eigen::Matrix3d &b) {
  const Eigen::Matrix3d Rz = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const double e0 = Eigen::AngleAxisd(a.transpose() * b).angle();
  const double e1 = Eigen::AngleAxisd(a.transpose() * b * Rz).angle();
  return std::min(e0, e1) * 180 / M_PI;
}

struct Figures {
  double centre_ss = 0, angle_ss = 0, worst_centre = 0, worst_angle = 0;
  int poses = 0, mismatched = 0, expected = 0, frames = 0;
  double locate_ms = 0;
};

void run_frame(const Scene &scene, const Locator &loc, Figures &f) {
  ViewDetections det[2];
  for (int v = 0; v < 2; ++v) {
    DetectorOptions o;
    o.camera = scene.cameras[v].intrinsics;
    const Detector detector(Catalog::thesis_default(), o);
    det[v] = detector.detect(render_view(scene, v).image);
  }
  // Ground truth: which target is in both views.
  const auto t0 = project_truth(scene, 0), t1 = project_truth(scene, 1);
  for (size_t i = 0; i < t0.size(); ++i)
    f.expected += t0[i].in_view && t1[i].in_view;
  // Mismatch check at the pair level: a pair's left and right detections
  // must image the same true target (centres within 3 px of its truth).
  const auto pairs = match_stereo(loc.model(), det[0], det[1]);
  for (const auto &p : pairs) {
    bool ok = false;
    for (size_t i = 0; i < t0.size(); ++i)
      if (t0[i].id == p.id &&
          (t0[i].center_px - det[0].targets[p.left_index].center_px).norm() <
              3 &&
          (t1[i].center_px - det[1].targets[p.right_index].center_px).norm() <
              3)
        ok = true;
    f.mismatched += !ok;
  }
  LocateStats st;
  const auto t0c = std::chrono::steady_clock::now();
  const FramePoses poses = loc.locate(det[0], det[1], &st);
  f.locate_ms += std::chrono::duration<double, std::milli>(
                     std::chrono::steady_clock::now() - t0c)
                     .count();
  ++f.frames;
  for (const auto &p : poses.targets) {
    const RenderTarget *t = truth_of(scene, p.id);
    ASSERT_TRUE(t);
    const double dc =
        (p.position_mm() - t->T_world_target.translation()).norm();
    const double da =
        angle_mod_half_turn_deg(p.rotation(), t->T_world_target.linear());
    f.centre_ss += dc * dc;
    f.angle_ss += da * da;
    f.worst_centre = std::max(f.worst_centre, dc);
    f.worst_angle = std::max(f.worst_angle, da);
    ++f.poses;
  }
}

} // namespace

TEST(EndToEnd, DefaultCellPoses) {
  const Scene base = make_default_cell();
  const auto model = true_model(base);
  const Locator loc(model, Catalog::thesis_default());
  Figures f;
  for (int frame = 0; frame < 6; ++frame) {
    Scene s = cell_at_frame(base, frame * 7);
    s.conditions.read_noise_dn = 1.0; // a real sensor's floor
    run_frame(s, loc, f);
  }
  const double centre_rms = std::sqrt(f.centre_ss / std::max(1, f.poses));
  const double angle_rms = std::sqrt(f.angle_ss / std::max(1, f.poses));
  std::printf("end to end: %d poses of %d targets in both views, %d "
              "mismatched pairs; centre rms %.4f mm (worst %.4f), orientation "
              "rms %.4f deg (worst %.4f)\n",
              f.poses, f.expected, f.mismatched, centre_rms, f.worst_centre,
              angle_rms, f.worst_angle);
  std::printf("Locator::locate: %.2f ms per frame of 7 targets (wall clock, "
              "informative)\n",
              f.locate_ms / std::max(1, f.frames));
  EXPECT_EQ(f.mismatched, 0);
  EXPECT_GE(f.poses, f.expected * 9 / 10);
  EXPECT_LE(centre_rms, 0.10);
  EXPECT_LE(angle_rms, 0.05);
}

// Collection (thesis 5.2) on rendered frames: detection JSON lines + the
// renderer's truth.json -> correspondences, labelled like the truth, then a
// calibration from them.
TEST(EndToEnd, CollectThenCalibrate) {
  const Scene base = make_default_cell();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string left_lines, right_lines,
      truth = "{\"poscom_truth\": 1, \"frames\": [";
  std::vector<Scene> scenes;
  for (int frame = 0; frame < 8; ++frame) {
    Scene s = base;
    s.conditions.read_noise_dn = 1.0;
    s.conditions.seed = 100 + uint64_t(frame);
    for (auto &t : s.targets) // move every card: points spread in depth
      t.T_world_target.translation() +=
          Eigen::Vector3d(30 * u(rng), 30 * u(rng), 150 * u(rng));
    for (int v = 0; v < 2; ++v) {
      DetectorOptions o;
      o.camera = s.cameras[v].intrinsics;
      const ViewDetections d = Detector(Catalog::thesis_default(), o)
                                   .detect(render_view(s, v).image);
      (v ? right_lines : left_lines) +=
          detections_json_line(frame, -1, v ? "right" : "left", d) + "\n";
    }
    truth += (frame ? "," : "") + truth_json(s, frame);
    scenes.push_back(s);
  }
  truth += "]}";
  DetectionSequence seq;
  read_detection_lines(left_lines, "left.jsonl", 0, seq);
  read_detection_lines(right_lines, "right.jsonl", 1, seq);
  const MeasuredSequence m =
      read_measured_positions(truth, "truth.json", Catalog::thesis_default());
  CollectStats st;
  const auto corr = collect_correspondences(seq, m, {}, &st);
  std::printf("collect: %zu correspondences from %d targets, half turns "
              "%d/%d\n",
              corr.size(), st.targets_used, st.half_turns[0], st.half_turns[1]);
  ASSERT_GE(corr.size(), 150u);
  // Every pixel is the detection of the very corner whose world point it
  // carries.
  const auto model = true_model(base);
  double worst = 0;
  for (const auto &c : corr)
    for (int v = 0; v < 2; ++v)
      worst =
          std::max(worst, (*model->project(v, c.world_mm) - c.px[v]).norm());
  EXPECT_LT(worst, 0.5);
  CalibrationOptions co;
  co.image_width = 1280;
  co.image_height = 1024;
  const PinholeCalibration cal = calibrate_pinhole(corr, co);
  std::printf("pinhole from collected corners: rms %.4f / %.4f px, fx %.2f "
              "(true 1500)\n",
              cal.report.cameras[0].rms_px, cal.report.cameras[1].rms_px,
              cal.params.left.K(0, 0));
  EXPECT_LT(cal.report.cameras[0].rms_px, 0.1);
  EXPECT_NEAR(cal.params.left.K(0, 0), 1500, 5);

  // The thesis DLT (cubic) from the same corners, then poses of the default
  // cell located with it (detector without intrinsics, as in the thesis).
  const DltCalibration dcal = calibrate_dlt(corr, co);
  const auto dlt = std::make_shared<DltStereoModel>(dcal.params);
  Scene s = base;
  s.conditions.read_noise_dn = 1.0;
  ViewDetections det[2];
  for (int v = 0; v < 2; ++v)
    det[v] =
        Detector(Catalog::thesis_default()).detect(render_view(s, v).image);
  const FramePoses poses =
      Locator(dlt, Catalog::thesis_default()).locate(det[0], det[1]);
  EXPECT_EQ(poses.reference, "world");
  double ss = 0;
  for (const auto &p : poses.targets)
    ss += (p.position_mm() - truth_of(s, p.id)->T_world_target.translation())
              .squaredNorm();
  const double rms = std::sqrt(ss / std::max<size_t>(1, poses.targets.size()));
  std::printf("dlt from collected corners: rms %.4f / %.4f px; default cell "
              "located with it: %zu targets, centre rms %.4f mm\n",
              dcal.report.cameras[0].rms_px, dcal.report.cameras[1].rms_px,
              poses.targets.size(), rms);
  EXPECT_EQ(poses.targets.size(), 7u);
  EXPECT_LT(rms, 0.05);

  // The same frame with each model's lens correction in the detector (the
  // elements do this when given the calibration): the DLT's polynomial
  // through edge_lens(), the pinhole fit's OpenCV distortion inline.
  const auto pinhole = std::make_shared<PinholeStereoModel>(cal.params);
  // Frame 0 (s) and 5 more of the cell (the effector moves, every frame
  // its own noise), rendered once; every path locates the same frames.
  std::vector<Scene> frames = {s};
  for (int f = 1; f < 6; ++f) {
    frames.push_back(cell_at_frame(base, f * 7));
    frames.back().conditions.read_noise_dn = 1.0;
  }
  std::vector<std::array<cv::Mat, 2>> images;
  for (const auto &sf : frames)
    images.push_back({render_view(sf, 0).image, render_view(sf, 1).image});
  auto located_rms = [&](const std::shared_ptr<const StereoModel> &m,
                         bool inline_pinhole, size_t *count,
                         size_t n_frames = 1) {
    double e = 0;
    *count = 0;
    for (size_t f = 0; f < n_frames; ++f) {
      ViewDetections d[2];
      for (int v = 0; v < 2; ++v) {
        DetectorOptions o;
        if (inline_pinhole)
          o.camera = pinhole->camera(v);
        else
          o.lens = edge_lens(m, v);
        d[v] = Detector(Catalog::thesis_default(), o).detect(images[f][v]);
      }
      const FramePoses fp =
          Locator(m, Catalog::thesis_default()).locate(d[0], d[1]);
      for (const auto &p : fp.targets) // world = left camera here
        e += (p.position_mm() -
              truth_of(frames[f], p.id)->T_world_target.translation())
                 .squaredNorm();
      *count += fp.targets.size();
    }
    return std::sqrt(e / double(std::max<size_t>(1, *count)));
  };
  // The DLT with a Brown lens (k1 k2 p1 p2 k3, the form of the rendered
  // lens) from the same corners.
  co.dlt_lens = DltLens::kBrown;
  const DltCalibration bcal = calibrate_dlt(corr, co);
  const auto brown = std::make_shared<DltStereoModel>(bcal.params);
  size_t n_dlt = 0, n_brown = 0, n_pin = 0, n_pin_lens = 0;
  const double rms_dlt_lens = located_rms(dlt, false, &n_dlt);
  const double rms_brown = located_rms(brown, false, &n_brown);
  const double rms_pin = located_rms(pinhole, true, &n_pin);
  const double rms_pin_lens = located_rms(pinhole, false, &n_pin_lens);
  std::printf("[ figures  ] default cell, centre rms: dlt with its lens "
              "correction in the detector %.4f mm (%zu targets), dlt with a "
              "brown lens (rms %.4f / %.4f px) %.4f mm (%zu), pinhole inline "
              "%.4f mm (%zu), pinhole through edge_lens %.4f mm (%zu); dlt / "
              "pinhole %.2fx, brown / pinhole %.2fx\n",
              rms_dlt_lens, n_dlt, bcal.report.cameras[0].rms_px,
              bcal.report.cameras[1].rms_px, rms_brown, n_brown, rms_pin, n_pin,
              rms_pin_lens, n_pin_lens, rms_dlt_lens / rms_pin,
              rms_brown / rms_pin);
  EXPECT_EQ(n_dlt, 7u);
  EXPECT_EQ(n_brown, 7u);
  EXPECT_EQ(n_pin, 7u);
  // Issue 13's criterion on the 6 frames (42 poses): one frame's 7 poses
  // move the ratios by +-20 % (frame 0 with clang ASan: cubic 0.90x, brown
  // 1.09x; with gcc 1.54x and 0.95x).
  size_t m_dlt = 0, m_brown = 0, m_pin = 0;
  const double rms6_dlt = located_rms(dlt, false, &m_dlt, frames.size());
  const double rms6_brown = located_rms(brown, false, &m_brown, frames.size());
  const double rms6_pin = located_rms(pinhole, true, &m_pin, frames.size());
  std::printf("[ figures  ] 6 frames of the cell, centre rms: dlt %.4f mm "
              "(%zu poses), brown %.4f mm (%zu), pinhole %.4f mm (%zu); dlt / "
              "pinhole %.2fx, brown / pinhole %.2fx\n",
              rms6_dlt, m_dlt, rms6_brown, m_brown, rms6_pin, m_pin,
              rms6_dlt / rms6_pin, rms6_brown / rms6_pin);
  EXPECT_EQ(m_brown, m_pin);
  EXPECT_GE(m_pin, 40u);
  // Why the cubic misses (measured on this frame and 6 frames of the
  // cell): not its edge straightening (with the true lens in the detector
  // the vertices are as far from the truth, 0.0145 px rms, and the cubic's
  // poses 0.0144 mm) nor the triangulation (refined on project()), but the
  // fit itself: its 25
  // parameters per camera carry the corners' noise (0.015 px) into the
  // model (0.0045 px at the cell's vertices, uncorrelated between the
  // cameras, hence depth), and the cubic cannot follow the lens (k1 -0.05,
  // k2 0.012: 0.0045 px residual on noise-free corners). With exact pixels
  // the cubic's poses are 0.0087 mm off, the pinhole's 0.0047; 5th and 7th
  // order follow the lens but carry more noise (1.43x, 1.83x). Measured
  // 1.54x (0.0145 vs 0.0094 mm; 1.18x over 6 frames). Its lens correction
  // must still beat none.
  EXPECT_LE(rms_dlt_lens, 1.6 * rms_pin);
  EXPECT_LT(rms_dlt_lens, rms);
  // The Brown lens, 16 parameters per camera like the pinhole's 15: issue
  // 13's "within 10 % of the pinhole path" holds. Measured over the 6
  // frames 1.00x with gcc (0.0160 mm both; the cubic 1.18x, 0.0189 mm) and
  // with clang ASan (0.0175 vs 0.0174 mm; the cubic 1.02x: its share of
  // the corners' noise depends on their draw); frame 0 alone 0.95x.
  EXPECT_LE(rms6_brown, 1.1 * rms6_pin);
  EXPECT_LE(rms6_dlt, 1.3 * rms6_pin);
  EXPECT_NEAR(rms_pin_lens, rms_pin, 1e-3); // one mapping, two code paths
}
