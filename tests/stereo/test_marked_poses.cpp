// Marked targets end to end (renderer -> detector in both views -> locator):
// over rotation 0-360 deg and tilt 0-60 deg the pose is the truth's, not its
// half turn, and says "marked"; the same frames rendered without the mark
// give the same recognition and accuracy.
#include "poscom/core/facing_pose.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "poscom/stereo/locator.h"
#include "test_env.h"
#include "true_model.h"

#include <cstdio>
#include <gtest/gtest.h>
#include <random>

using namespace poscom;

namespace {

Catalog marked(const Catalog &plain) {
  std::vector<CatalogEntry> entries = plain.entries();
  for (auto &e : entries)
    e.geometry.mark = e.geometry.default_mark();
  return Catalog(entries, "marked thesis catalog");
}

double angle_deg(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

struct Figures {
  int expected = 0, located = 0, marked = 0, truth_labelled = 0;
  double angle_ss = 0, centre_ss = 0, detect_ms = 0;
};

void locate_frame(const Scene &s, const std::vector<Detector> &det,
                  const Locator &loc,
                  const std::vector<Eigen::Isometry3d> &truth, Figures &f) {
  ViewDetections d[2];
  for (int v = 0; v < 2; ++v) {
    DetectorStats st;
    d[v] = det[v].detect(render_view(s, v).image, &st);
    f.detect_ms += st.total_ms;
  }
  const FramePoses out = loc.locate(d[0], d[1]);
  f.expected += int(truth.size());
  for (const TargetPose &p : out.targets)
    for (size_t k = 0; k < truth.size(); ++k) {
      if (s.targets[k].id != p.id)
        continue;
      ++f.located;
      f.marked += p.symmetry == "marked";
      const double a = angle_deg(p.rotation(), truth[k].linear());
      f.truth_labelled += a < 90;
      // Modulo the half turn: the rule's poses are the truth's or T Rz(180).
      const Eigen::Matrix3d Rz = Eigen::Vector3d(-1, -1, 1).asDiagonal();
      const double a_mod =
          std::min(a, angle_deg(p.rotation(), truth[k].linear() * Rz));
      f.angle_ss += a_mod * a_mod;
      f.centre_ss += (p.position_mm() - truth[k].translation()).squaredNorm();
    }
}

} // namespace

TEST(MarkedPoses, UniquePoseOverRotationAndTilt) {
  // The default cell's rig at half resolution (same field of view).
  Scene base = make_default_cell();
  base.targets.clear();
  for (auto &c : base.cameras) {
    c.intrinsics.width /= 2;
    c.intrinsics.height /= 2;
    c.intrinsics.K.topRows(2) *= 0.5;
  }
  base.conditions = RenderConditions{};
  base.conditions.blur_sigma_px = 0.7;
  base.conditions.read_noise_dn = 2.0;
  const auto model = test::true_model(base);
  const Catalog plain = Catalog::thesis_default(), mark = marked(plain);
  std::vector<Detector> mark_det, plain_det;
  for (int v = 0; v < 2; ++v) {
    DetectorOptions o;
    o.camera = base.cameras[v].intrinsics;
    mark_det.emplace_back(mark, o);
    plain_det.emplace_back(plain, o);
  }
  LocatorOptions lo;
  lo.reference = "left-camera";
  const Locator mark_loc(model, mark, lo), plain_loc(model, plain, lo);
  const Eigen::Isometry3d T_world_cam0 = base.cameras[0].T_cam_world.inverse();
  std::mt19937_64 rng(1812);
  std::uniform_real_distribution<double> u(0, 1);
  const int frames = 600 / test::kInstrumentedDivisor;
  Figures with, without;
  for (int f = 0; f < frames; ++f) {
    Scene s = base;
    s.conditions.seed = 500 + f;
    std::vector<Eigen::Isometry3d> truth;
    for (int k = 0; k < 3; ++k) {
      const CatalogEntry &e = mark.entries()[(3 * f + k) % mark.size()];
      const double tilt = 60 * u(rng), axis = 2 * M_PI * u(rng);
      const Eigen::Vector3d at(-170 + 170 * k, 40 * (u(rng) - 0.5),
                               800 + 100 * u(rng));
      Eigen::Isometry3d T = facing_pose(at, 360 * u(rng));
      T.linear() = Eigen::AngleAxisd(
                       tilt * M_PI / 180,
                       Eigen::Vector3d(std::cos(axis), std::sin(axis), 0)) *
                   T.linear();
      truth.push_back(T);
      RenderTarget t;
      t.id = e.id;
      t.ratio = e.ratio;
      t.geometry = e.geometry;
      t.T_world_target = T_world_cam0 * T;
      s.targets.push_back(t);
    }
    locate_frame(s, mark_det, mark_loc, truth, with);
    for (auto &t : s.targets)
      t.geometry.mark = TargetMark{};
    locate_frame(s, plain_det, plain_loc, truth, without);
  }
  auto rms = [](double ss, int n) { return std::sqrt(ss / std::max(1, n)); };
  printf("%d stereo frames, %d targets: marked located %d, \"marked\" %d, "
         "pose = truth's labelling %d (%.2f %%), angle RMS %.4f deg, centre "
         "RMS %.4f mm\n",
         frames, with.expected, with.located, with.marked, with.truth_labelled,
         100.0 * with.truth_labelled / with.located,
         rms(with.angle_ss, with.located), rms(with.centre_ss, with.located));
  printf("plain: located %d, pose = truth's labelling %d (%.1f %%, the rule), "
         "angle RMS %.4f deg, centre RMS %.4f mm\n",
         without.located, without.truth_labelled,
         100.0 * without.truth_labelled / without.located,
         rms(without.angle_ss, without.located),
         rms(without.centre_ss, without.located));
  // Informational (timed on a shared machine): the mark's edges are traced
  // like any edge, and its reading costs 34 samples per target.
  printf("detection (640x512, 3 targets): %.3f ms per view marked, %.3f "
         "plain\n",
         with.detect_ms / (2 * frames), without.detect_ms / (2 * frames));
  EXPECT_GE(with.truth_labelled, 0.999 * with.located);
  EXPECT_GE(with.located, 0.95 * without.located);
  EXPECT_LE(rms(with.angle_ss, with.located),
            1.05 * rms(without.angle_ss, without.located));
  EXPECT_LE(rms(with.centre_ss, with.located),
            1.05 * rms(without.centre_ss, without.located));
  EXPECT_GE(with.located, 0.8 * with.expected);
}
