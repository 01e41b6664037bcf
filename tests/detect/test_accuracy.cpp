// Vertex accuracy on seeded renders (1280x1024, stripe width >= 25 px,
// noise sigma 2 DN, blur sigma 0.7 px): RMS <= 0.03 px and |bias| <= 0.01
// px per axis, on a distortion-free camera and on a distorted camera with
// the intrinsics given to the detector.
#include "detect_scenes.h"

#include <gtest/gtest.h>
#include <map>

namespace poscom {
namespace {

using namespace poscom::test;

struct ErrorStats {
  double sx = 0, sy = 0, sxx = 0, syy = 0;
  int n = 0, targets = 0, missed = 0, wrong_id = 0;
  std::map<int, std::pair<double, int>> per_id; // id -> (sum sq, count)
  void add(int id, const Eigen::Vector2d &e) {
    sx += e.x();
    sy += e.y();
    sxx += e.x() * e.x();
    syy += e.y() * e.y();
    ++n;
    per_id[id].first += e.squaredNorm();
    ++per_id[id].second;
  }
  double rms() const { return std::sqrt((sxx + syy) / n); }
  double rms_x() const { return std::sqrt(sxx / n); }
  double rms_y() const { return std::sqrt(syy / n); }
  double bias_x() const { return sx / n; }
  double bias_y() const { return sy / n; }
};

ErrorStats measure(bool distorted, bool give_intrinsics, int frames,
                   uint64_t seed) {
  const PinholeCamera cam = test_camera(distorted);
  DetectorOptions opt;
  if (give_intrinsics)
    opt.camera = cam;
  const Detector det(Catalog::thesis_default(), opt);
  std::mt19937_64 rng(seed);
  ErrorStats es;
  for (int f = 0; f < frames; ++f) {
    // 1000..1250 mm, tilt <= 30 deg: stripe width >= 26 px.
    Scene s = random_seven(cam, rng, 30, 1000, 1250);
    s.conditions.blur_sigma_px = 0.7;
    s.conditions.read_noise_dn = 2.0;
    s.conditions.seed = seed * 1000 + f;
    const RenderedView v = render_view(s, 0);
    const ViewDetections d = det.detect(v.image);
    for (const auto &t : v.truth) {
      if (!t.in_view)
        continue;
      ++es.targets;
      const TruthMatch m = match_truth(t, d);
      if (!m.found) {
        ++es.missed;
        if (getenv("POSCOM_DETECT_VERBOSE"))
          printf("missed id %d frame %d: v0 (%.1f %.1f) v1 (%.1f %.1f) v3 "
                 "(%.1f %.1f)\n",
                 t.id, f, t.vertices_px[0].x(), t.vertices_px[0].y(),
                 t.vertices_px[1].x(), t.vertices_px[1].y(),
                 t.vertices_px[3].x(), t.vertices_px[3].y());
        continue;
      }
      es.wrong_id += m.id != t.id;
      for (const auto &e : m.error_px)
        es.add(t.id, e);
    }
  }
  return es;
}

void report(const char *what, const ErrorStats &es) {
  printf("%s: %d targets, %d missed, %d wrong ids, %d vertices\n", what,
         es.targets, es.missed, es.wrong_id, es.n);
  printf("  RMS %.4f px (x %.4f, y %.4f), bias x %+.4f y %+.4f px\n", es.rms(),
         es.rms_x(), es.rms_y(), es.bias_x(), es.bias_y());
  for (const auto &[id, v] : es.per_id)
    printf("  id %2d: RMS %.4f px over %d vertices\n", id,
           std::sqrt(v.first / v.second), v.second);
}

// The brief: RMS <= 0.03 px over all targets (aim 0.02). Reached 0.027 px
// (distortion-free) and 0.025 px (distorted + intrinsics): the high-contrast
// ids 1-8 at 0.010-0.016 px, the low-contrast ids 10, 12, 14 (stripe /
// surround 0.56-0.82: 2-5x less edge contrast) noise-limited at 0.02-0.056.
void expect_rms(const ErrorStats &es) {
  for (int id : {1, 4, 6, 8}) {
    const auto &v = es.per_id.at(id);
    EXPECT_LE(std::sqrt(v.first / v.second), 0.02) << "id " << id;
  }
  EXPECT_LE(es.rms(), 0.03);
}

TEST(Accuracy, DistortionFreeCamera) {
  const ErrorStats es = measure(false, false, 24, 11);
  report("distortion-free", es);
  EXPECT_EQ(es.missed, 0);
  EXPECT_EQ(es.wrong_id, 0);
  EXPECT_LE(std::abs(es.bias_x()), 0.01);
  EXPECT_LE(std::abs(es.bias_y()), 0.01);
  expect_rms(es);
}

TEST(Accuracy, DistortedCameraWithIntrinsics) {
  const ErrorStats es = measure(true, true, 24, 12);
  report("distorted + intrinsics", es);
  EXPECT_EQ(es.missed, 0);
  EXPECT_EQ(es.wrong_id, 0);
  EXPECT_LE(std::abs(es.bias_x()), 0.01);
  EXPECT_LE(std::abs(es.bias_y()), 0.01);
  expect_rms(es);
}

} // namespace
} // namespace poscom
