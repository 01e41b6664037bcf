// bench_crb: the Cramer-Rao bound of the vertex positions, the physical
// limit of any unbiased detector for the plain recall class (noise 1 DN,
// blur 0.6 px, gain 0.8-1, tilt to 40 deg; recall_classes.h), next to the
// detector's measured vertex RMS on the same renders.
//
// The image model is the renderer's own noise-free image (exact polygon
// integration, Gaussian blur) as a function of 11 parameters per target:
// its pose (6), the focal lengths fx and fy (with the pose they span the 8
// degrees of freedom of the homography the detector estimates), the
// light, the stripe ratio and the blur, the last three nuisances the
// detector estimates as well. Fisher information from central differences
// of the rendered DN over the read noise and quantisation variance; the
// vertex covariance is the vertices' Jacobian through its inverse.
//
//   bench_crb [--frames N] [--seed S]
#include "recall_classes.h"

#include <Eigen/Dense>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/imgproc.hpp>

using namespace poscom;
using namespace poscom::test;

namespace {

constexpr int kParams = 11;
// Pixels counted: within the stripes' outline grown by about this much.
constexpr double kMaskMarginPx = 8.0;

// The scene with parameter k moved by `step` (target `ti` of the scene).
Scene perturbed(const Scene &s, int ti, int k, double step) {
  Scene p = s;
  RenderTarget &t = p.targets[ti];
  PinholeCamera &cam = p.cameras[0].intrinsics;
  if (k < 3) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[k] = step;
    t.T_world_target.translation() += t.T_world_target.linear() * d;
  } else if (k < 6) {
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    axis[k - 3] = 1;
    t.T_world_target.linear() =
        t.T_world_target.linear() * Eigen::AngleAxisd(step, axis).matrix();
  } else if (k == 6) {
    cam.K(0, 0) += step;
  } else if (k == 7) {
    cam.K(1, 1) += step;
  } else if (k == 8) {
    p.conditions.lighting_gain += step;
  } else if (k == 9) {
    t.ratio += step;
  } else {
    p.conditions.blur_sigma_px += step;
  }
  return p;
}

// Steps: 0.05 mm, 1e-4 rad, 0.05 px of focal length, 1e-3 of light and
// ratio, 1e-3 px of blur: small against the model's curvature, large
// against the float precision of the rendered image.
double step_of(int k) {
  const double steps[kParams] = {0.05, 0.05, 0.05, 1e-4, 1e-4, 1e-4,
                                 0.05, 0.05, 1e-3, 1e-3, 1e-3};
  return steps[k];
}

struct Bound {
  double vertex_var = 0; // trace of the vertex covariance / 8 (px^2)
  bool ok = false;
};

Bound target_bound(const Scene &full, int ti) {
  Scene s = full;
  s.targets = {full.targets[ti]};
  // The read noise and the quantisation step (1 DN wide).
  const double var =
      s.conditions.read_noise_dn * s.conditions.read_noise_dn + 1.0 / 12.0;
  std::vector<cv::Mat> d(kParams);
  Eigen::Matrix<double, 16, kParams> Jv;
  for (int k = 0; k < kParams; ++k) {
    const double h = step_of(k);
    const Scene a = perturbed(s, 0, k, h), b = perturbed(s, 0, k, -h);
    const RenderedView ra = render_view(a, 0), rb = render_view(b, 0);
    // DN of the 8-bit image per unit of the parameter (gamma 1, black 0).
    d[k] = (ra.linear - rb.linear) * (255.0 / (2 * h));
    const auto ta = project_truth(a, 0), tb = project_truth(b, 0);
    if (ta.empty() || tb.empty())
      return {};
    for (int i = 0; i < 8; ++i)
      Jv.block<2, 1>(2 * i, k) =
          (ta[0].vertices_px[i] - tb[0].vertices_px[i]) / (2 * h);
  }
  // Only the stripes and the card just around them: the card's own outline
  // moves with the pose too, but its size is no part of the target model
  // (the detector never uses it), so its information is not counted.
  const auto t0 = project_truth(s, 0);
  if (t0.empty())
    return {};
  const auto &v = t0[0].vertices_px;
  const Eigen::Vector2d c = t0[0].center_px;
  double half = 1e300;
  for (int i : TargetGeometry::kExternalCorners)
    half = std::min(half, (v[i] - c).norm() * 0.5);
  const double grow = 1 + kMaskMarginPx / half;
  std::vector<cv::Point> outline;
  for (int i : TargetGeometry::kExternalCorners) {
    const Eigen::Vector2d p = c + grow * (v[i] - c);
    outline.emplace_back(static_cast<int>(std::lround(p.x())),
                         static_cast<int>(std::lround(p.y())));
  }
  cv::Mat mask = cv::Mat::zeros(d[0].size(), CV_32F);
  cv::fillConvexPoly(mask, outline, cv::Scalar(1.0));
  for (auto &m : d)
    m = m.mul(mask);
  Eigen::Matrix<double, kParams, kParams> F;
  for (int a = 0; a < kParams; ++a)
    for (int b = a; b < kParams; ++b)
      F(a, b) = F(b, a) = d[a].dot(d[b]) / var;
  Eigen::LDLT<Eigen::Matrix<double, kParams, kParams>> ldlt(F);
  if (ldlt.info() != Eigen::Success)
    return {};
  const Eigen::Matrix<double, 16, 16> cov = Jv * ldlt.solve(Jv.transpose());
  return {cov.trace() / 8, true};
}

} // namespace

int main(int argc, char **argv) {
  int frames = 6;
  uint64_t seed = 14;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else {
      fprintf(stderr, "usage: bench_crb [--frames N] [--seed S]\n");
      return 2;
    }
  }
  std::mt19937_64 rng(seed);
  std::map<int, std::array<double, 4>> by_id; // bound ss, n, measured ss, n
  for (int f = 0; f < frames; ++f) {
    const RecallFrame rf = plain_frame(rng);
    const RenderedView v = render_view(rf.scene, 0);
    const ViewDetections det =
        Detector(Catalog::thesis_default(), rf.options).detect(v.image);
    for (size_t ti = 0; ti < rf.scene.targets.size(); ++ti) {
      const TargetTruth &t = v.truth[ti];
      if (!t.in_view || !t.facing)
        continue;
      const Bound b = target_bound(rf.scene, static_cast<int>(ti));
      const TruthMatch m = match_truth(t, det);
      if (!b.ok || !m.found || m.id != t.id)
        continue;
      auto &e = by_id[t.id];
      e[0] += b.vertex_var * 8;
      e[1] += 8;
      for (const auto &err : m.error_px)
        e[2] += err.squaredNorm();
      e[3] += 8;
    }
    fprintf(stderr, "frame %d of %d\r", f + 1, frames);
  }
  double bs = 0, bn = 0, ms = 0, mn = 0;
  printf("Cramer-Rao bound of the vertex RMS (plain class: noise 1 DN, blur "
         "0.6 px), %d frames\n",
         frames);
  for (const auto &[id, e] : by_id) {
    printf("  id %2d: bound %.4f px, measured %.4f px, ratio %.2f (%d "
           "vertices)\n",
           id, std::sqrt(e[0] / e[1]), std::sqrt(e[2] / e[3]),
           std::sqrt(e[2] / e[3]) / std::sqrt(e[0] / e[1]),
           static_cast<int>(e[1]));
    bs += e[0];
    bn += e[1];
    ms += e[2];
    mn += e[3];
  }
  if (bn > 0)
    printf("  all:   bound %.4f px, measured %.4f px, ratio %.2f\n",
           std::sqrt(bs / bn), std::sqrt(ms / mn),
           std::sqrt(ms / mn) / std::sqrt(bs / bn));
  return 0;
}
