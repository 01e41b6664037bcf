// response=auto (docs/camera-response.md, "Automatic response"): the camera
// response estimated from the targets in view. Seeded renders of cameras in
// video mode (gamma 0.45, 0.6), with black levels 0-16 DN, and linear ones.
#include "detect_scenes.h"
#include "test_env.h"

#include "poscom/detect/auto_response.h"
#include "poscom/render/scene.h"

#include <chrono>
#include <cstdio>
#include <gtest/gtest.h>

using namespace poscom;
using namespace poscom::test;

namespace {

struct Camera {
  double gamma = 1, black_dn = 0;
};

Scene scene_for(const Camera &cam, uint64_t seed, int targets) {
  std::mt19937_64 rng(seed);
  Scene s = random_seven(test_camera(false), rng, 40, 1000, 1400);
  s.targets.resize(targets);
  std::uniform_real_distribution<double> u(0, 1);
  s.conditions.gamma = cam.gamma;
  s.conditions.black_level = cam.black_dn;
  s.conditions.lighting_gain = 0.35 + 0.6 * u(rng);
  s.conditions.blur_sigma_px = 0.6;
  s.conditions.read_noise_dn = 1.0;
  s.conditions.seed = seed;
  return s;
}

struct Tally {
  int targets = 0, found = 0, wrong = 0, unidentified = 0;
  /// Found by a detector given the true response (the reference).
  int found_given = 0;
  double worst_gamma_error = 0, worst_black_error_dn = 0;
  void add(const Tally &t) {
    targets += t.targets;
    found += t.found;
    wrong += t.wrong;
    unidentified += t.unidentified;
    found_given += t.found_given;
    worst_gamma_error = std::max(worst_gamma_error, t.worst_gamma_error);
    worst_black_error_dn =
        std::max(worst_black_error_dn, t.worst_black_error_dn);
  }
};

// One frame through the detector: found = right id; wrong = any other id
// on a truth target, or a named detection on no target.
Tally score(const RenderedView &v, const ViewDetections &d) {
  Tally t;
  for (const auto &truth : v.truth) {
    if (!truth.in_view)
      continue;
    ++t.targets;
    const TruthMatch m = match_truth(truth, d);
    t.found += m.found && m.id == truth.id;
    t.wrong += m.found && m.id != truth.id;
  }
  t.wrong += unmatched_detections(v.truth, d);
  t.unidentified = static_cast<int>(d.unidentified.size());
  return t;
}

// `streams` cold starts of `frames` frames each (a new scene every frame).
Tally run_camera(const Camera &cam, int streams, int frames, int targets,
                 uint64_t seed) {
  Tally all;
  DetectorOptions given;
  given.response.gamma = cam.gamma;
  given.response.black_level_dn = cam.black_dn;
  const Detector reference(Catalog::thesis_default(), given);
  for (int s = 0; s < streams; ++s) {
    AutoResponseDetector det(Catalog::thesis_default(), DetectorOptions{});
    for (int f = 0; f < frames; ++f) {
      const RenderedView v =
          render_view(scene_for(cam, seed + 1000 * s + f, targets), 0);
      Tally t = score(v, det.detect(v.image));
      t.found_given = score(v, reference.detect(v.image)).found;
      if (det.tracker().established()) {
        const CameraResponse &r = det.tracker().current();
        t.worst_gamma_error = std::abs(r.gamma - cam.gamma);
        t.worst_black_error_dn = std::abs(r.black_level_dn - cam.black_dn);
      }
      all.add(t);
    }
  }
  return all;
}

void print(const char *what, const Tally &t) {
  std::printf("%s: %d of %d targets found (%d with the response given), %d "
              "wrong ids, %d unidentified, gamma error <= %.4f, black error "
              "<= %.2f DN\n",
              what, t.found, t.targets, t.found_given, t.wrong, t.unidentified,
              t.worst_gamma_error, t.worst_black_error_dn);
}

} // namespace

// Cameras in video mode with black levels 0-16 DN: every frame counts, the
// first of each stream included (a cold start, seven ids in view).
TEST(AutoResponse, VideoModeCamerasFromTheFirstFrame) {
  const int streams = 10, frames = 30 / kInstrumentedDivisor;
  const Camera cameras[] = {
      {0.45, 0}, {0.45, 8}, {0.45, 16}, {0.6, 0}, {0.6, 16}};
  uint64_t seed = 1;
  for (const Camera &cam : cameras) {
    const Tally t = run_camera(cam, streams, frames, 7, seed);
    seed += 100000;
    char what[64];
    std::snprintf(what, sizeof what, "gamma %.2f black %.0f DN", cam.gamma,
                  cam.black_dn);
    print(what, t);
    EXPECT_EQ(t.wrong, 0) << what;
    EXPECT_GE(t.found, 0.99 * t.targets) << what;
    EXPECT_LE(t.worst_gamma_error, 0.02) << what;
  }
}

// A linear camera: the same ids and vertices as the detector told gamma 1.
TEST(AutoResponse, LinearCameraAsIfTheResponseWereGiven) {
  const Detector fixed(Catalog::thesis_default());
  AutoResponseDetector det(Catalog::thesis_default(), DetectorOptions{});
  int found_fixed = 0, found_auto = 0;
  double worst_px = 0, ms_auto = 0, ms_fixed = 0;
  for (int f = 0; f < 40 / kInstrumentedDivisor; ++f) {
    const RenderedView v = render_view(scene_for({1, 0}, 500 + f, 7), 0);
    const auto t0 = std::chrono::steady_clock::now();
    const ViewDetections a = det.detect(v.image);
    const auto t1 = std::chrono::steady_clock::now();
    const ViewDetections b = fixed.detect(v.image);
    const auto t2 = std::chrono::steady_clock::now();
    if (f > 0) { // the first frame is detected twice, by design
      ms_auto += std::chrono::duration<double, std::milli>(t1 - t0).count();
      ms_fixed += std::chrono::duration<double, std::milli>(t2 - t1).count();
    }
    found_fixed += score(v, b).found;
    found_auto += score(v, a).found;
    EXPECT_EQ(score(v, a).wrong, 0);
    for (const auto &ta : a.targets)
      for (const auto &tb : b.targets)
        if (ta.id == tb.id)
          for (int i = 0; i < 8; ++i)
            worst_px = std::max(worst_px,
                                (ta.vertices_px[i] - tb.vertices_px[i]).norm());
  }
  std::printf("linear camera: auto %d, gamma 1 given %d found; vertices "
              "differ <= %.5f px; gamma estimate %.4f; time auto / given "
              "%.2f (printed, not asserted)\n",
              found_auto, found_fixed, worst_px, det.tracker().current().gamma,
              ms_auto / ms_fixed);
  EXPECT_EQ(found_auto, found_fixed);
  EXPECT_LE(worst_px, 0.002);
}

// One target alone says nothing about the response: any id fits it under
// some gamma. It is reported unidentified, with its ratio; two targets
// are named only where one reading explains them.
TEST(AutoResponse, OneIdAloneIsNeverNamed) {
  int alone = 0, named_alone = 0, pairs = 0, named_pairs = 0, wrong = 0,
      reported = 0;
  for (int k = 0; k < 60 / kInstrumentedDivisor; ++k) {
    const Camera cam{k % 3 == 0   ? 0.45
                     : k % 3 == 1 ? 0.6
                                  : 1.0,
                     k % 2 ? 8.0 : 0.0};
    for (int n : {1, 2}) {
      AutoResponseDetector det(Catalog::thesis_default(), DetectorOptions{});
      const RenderedView v = render_view(scene_for(cam, 700 + k, n), 0);
      const ViewDetections d = det.detect(v.image);
      const Tally t = score(v, d);
      wrong += t.wrong;
      (n == 1 ? alone : pairs) += t.targets;
      (n == 1 ? named_alone : named_pairs) += t.found + t.wrong;
      if (n == 1 && t.targets == 1) {
        reported += d.unidentified.size() == 1;
        for (const auto &u : d.unidentified) {
          EXPECT_GT(u.ratio, 0);
          EXPECT_EQ(u.id, -1);
        }
      }
    }
  }
  std::printf("one target: %d named of %d, %d reported unidentified; two "
              "targets: %d named of %d; %d wrong\n",
              named_alone, alone, reported, named_pairs, pairs, wrong);
  EXPECT_EQ(named_alone, 0);
  EXPECT_EQ(wrong, 0);
}

// Once the response is known, a target alone is named under it.
TEST(AutoResponse, TheEstimateCarriesToFramesWithOneTarget) {
  const Camera cam{0.45, 8};
  AutoResponseDetector det(Catalog::thesis_default(), DetectorOptions{});
  const RenderedView first = render_view(scene_for(cam, 800, 7), 0);
  EXPECT_EQ(score(first, det.detect(first.image)).found, 7);
  int found = 0, total = 0;
  for (int f = 1; f <= 10; ++f) {
    const RenderedView v = render_view(scene_for(cam, 800 + f, 1), 0);
    const Tally t = score(v, det.detect(v.image));
    EXPECT_EQ(t.wrong, 0);
    found += t.found;
    total += t.targets;
  }
  EXPECT_EQ(found, total);
}

// The camera switched from linear to video mode mid-stream: the frames in
// between name nothing they cannot support, and the new response is taken
// within a few frames.
TEST(AutoResponse, ACameraThatChangesModeIsFollowed) {
  AutoResponseDetector det(Catalog::thesis_default(), DetectorOptions{});
  int wrong = 0, frames_to_recover = -1;
  for (int f = 0; f < 20; ++f) {
    const Camera cam = f < 5 ? Camera{1, 0} : Camera{0.45, 0};
    const RenderedView v = render_view(scene_for(cam, 900 + f, 7), 0);
    const Tally t = score(v, det.detect(v.image));
    wrong += t.wrong;
    if (f >= 5 && frames_to_recover < 0 && t.found == t.targets &&
        std::abs(det.tracker().current().gamma - 0.45) < 0.02)
      frames_to_recover = f - 5;
  }
  std::printf("mode change: %d wrong ids, response followed after %d "
              "frames\n",
              wrong, frames_to_recover);
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(frames_to_recover, 0);
  EXPECT_LE(frames_to_recover, 6);
}
