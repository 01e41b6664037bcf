// Tracking (tracker.h) on seeded renders: a tracked frame gives what a full
// detection of it gives (same vertices on static targets, ids read from
// scratch), lost targets are re-acquired, entering ones found by the next
// full scan, and every target in view is found on a moving sequence.
#include "bench_scenes.h"
#include "detect_scenes.h"
#include "poscom/core/error.h"
#include "poscom/detect/homography.h"
#include "poscom/detect/tracker.h"
#include "test_env.h"

#include <gtest/gtest.h>

namespace poscom {
namespace {

using namespace poscom::test;

// One target's motion in the image: centre c0 + (amp.x sin(omega_x t +
// phase), amp.y sin(omega t + phase)) (px), in-plane turn angle0 +
// turn_rate * t (deg), tilt tilt_amp sin(omega t) about a fixed in-plane
// axis.
struct Mover {
  int entry = 0; // catalog index
  Eigen::Vector2d c0, amp;
  double omega = 0, omega_x = 0, phase = 0, z = 1100;
  double angle0 = 0, turn_rate = 0, tilt_amp = 0, tilt_axis = 0;
};

Scene moving_scene(const std::vector<Mover> &movers, double t,
                   const std::string &background, uint64_t seed) {
  const PinholeCamera cam = test_camera(false);
  Scene s = one_camera_scene(cam);
  const Catalog cat = Catalog::thesis_default();
  for (const Mover &m : movers) {
    const Eigen::Vector2d c =
        m.c0 + Eigen::Vector2d(m.amp.x() * std::sin(m.omega_x * t + m.phase),
                               m.amp.y() * std::sin(m.omega * t + m.phase));
    const Eigen::Vector3d p((c.x() - cam.K(0, 2)) * m.z / cam.K(0, 0),
                            (c.y() - cam.K(1, 2)) * m.z / cam.K(1, 1), m.z);
    s.targets.push_back(make_target(
        cat.entries()[m.entry],
        test::card_pose(p, m.angle0 + m.turn_rate * t,
                        m.tilt_amp * std::sin(m.omega * t), m.tilt_axis)));
  }
  if (!background.empty())
    s.conditions.background_image = photo_dir() + "/" + background;
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 2.0;
  s.conditions.seed = seed;
  return s;
}

// Seven targets on a 4-3 grid, each at rest.
std::vector<Mover> seven_at_rest(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Mover> ms;
  for (int i = 0; i < 7; ++i) {
    Mover m;
    m.entry = i;
    m.c0 = {i < 4 ? 200 + 290 * i : 350 + 290 * (i - 4), i < 4 ? 270 : 730};
    m.amp = Eigen::Vector2d::Zero();
    m.z = 1000 + 200 * u(rng);
    m.angle0 = 360 * u(rng);
    m.tilt_axis = 360 * u(rng);
    ms.push_back(m);
  }
  return ms;
}

// Largest vertex difference between two detection lists of one frame
// (matched by centre, labelling as reported); -1 when they do not pair.
double max_vertex_difference(const ViewDetections &a, const ViewDetections &b) {
  if (a.targets.size() != b.targets.size())
    return -1;
  double worst = 0;
  for (const auto &da : a.targets) {
    const TargetDetection *match = nullptr;
    for (const auto &db : b.targets)
      if ((da.center_px - db.center_px).norm() < 5)
        match = &db;
    if (!match || match->id != da.id)
      return -1;
    for (int i = 0; i < 8; ++i)
      worst =
          std::max(worst, (da.vertices_px[i] - match->vertices_px[i]).norm());
  }
  return worst;
}

// Static targets: each tracked frame (new noise every frame) equals the
// full detection of the same frame, on the plain background, on a
// photograph, with lens distortion corrected (the crop's lens) and with
// the same distortion and no intrinsics (each target's radial term, about
// the frame's centre, not the region's).
TEST(Tracker, StaticTargetsMatchFullDetection) {
  struct Case {
    const char *name, *background;
    bool distorted, intrinsics;
  };
  for (const Case c : {Case{"plain", "", false, false},
                       Case{"photograph", "building.jpg", false, false},
                       Case{"distorted", "home.jpg", true, true},
                       Case{"curved", "home.jpg", true, false}}) {
    DetectorOptions o;
    if (c.intrinsics)
      o.camera = test_camera(true);
    const auto det =
        std::make_shared<const Detector>(Catalog::thesis_default(), o);
    TrackerOptions to;
    to.full_scan_period = 1000;
    Tracker tracker(det, to);
    double worst = 0;
    int tracked_frames = 0;
    const int frames = std::max(2, 6 / kInstrumentedDivisor);
    for (int f = 0; f < frames; ++f) {
      Scene s = moving_scene(seven_at_rest(7), 0, c.background, 100 + f);
      if (c.distorted)
        s.cameras[0].intrinsics = test_camera(true);
      const RenderedView v = render_view(s, 0);
      TrackerStats st;
      DetectionEvidence ev, full_ev;
      const ViewDetections tracked = tracker.track(v.image, &st, &ev);
      const ViewDetections full = det->detect(v.image, nullptr, &full_ev);
      EXPECT_EQ(full.targets.size(), 7u) << c.name;
      // The evidence (the response estimate's input) holds the same levels.
      ASSERT_EQ(ev.targets.size(), tracked.targets.size()) << c.name;
      size_t levels = 0, full_levels = 0;
      for (const auto &l : ev.targets)
        levels += l.dark_dn.size();
      for (const auto &l : full_ev.targets)
        full_levels += l.dark_dn.size();
      EXPECT_EQ(levels, full_levels) << c.name;
      const double d = max_vertex_difference(tracked, full);
      EXPECT_GE(d, 0) << c.name << " frame " << f << ": lists differ";
      worst = std::max(worst, d);
      tracked_frames += st.full_scan == TrackerStats::FullScan::kNone;
      if (f > 0) {
        EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kNone) << c.name;
        EXPECT_EQ(st.found_in_region, 7) << c.name;
        EXPECT_EQ(st.lost, 0) << c.name;
        // New noise in every frame is no change to watch.
        EXPECT_EQ(st.watch_regions, 0) << c.name;
        EXPECT_FALSE(st.watch_skipped) << c.name;
      }
    }
    printf("%-10s tracked frames %d, largest vertex difference from full "
           "detection %.2g px\n",
           c.name, tracked_frames, worst);
    EXPECT_LE(worst, 0.002) << c.name;
  }
}

// A target replaced by another id between two frames, at the same place:
// the tracked frame reads the new id (never carries the old one over).
TEST(Tracker, SwappedTargetIsReidentified) {
  const Detector det(Catalog::thesis_default());
  TrackerOptions to;
  to.full_scan_period = 1000;
  Tracker tracker(det, to);
  std::vector<Mover> ms = seven_at_rest(11);
  for (int f = 0; f < 3; ++f) {
    if (f == 2)
      std::swap(ms[1].entry, ms[5].entry); // two ids change places
    const RenderedView v = render_view(moving_scene(ms, 0, "", 200 + f), 0);
    TrackerStats st;
    const ViewDetections d = tracker.track(v.image, &st);
    for (const auto &t : v.truth) {
      const TruthMatch m = match_truth(t, d);
      EXPECT_TRUE(m.found) << "frame " << f << " id " << t.id;
      EXPECT_EQ(m.id, t.id) << "frame " << f;
    }
    if (f == 2) {
      EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kNone);
      EXPECT_EQ(st.id_changes, 2);
    }
  }
}

// A target that jumps beyond its region is lost and re-acquired by the
// full scan of the same frame; one hidden for a frame is dropped and
// re-acquired by the next periodic full scan.
TEST(Tracker, LostTargetIsReacquired) {
  const Detector det(Catalog::thesis_default());
  TrackerOptions to;
  to.full_scan_period = 4;
  to.watch_changes = false; // the periodic scan alone
  Tracker tracker(det, to);
  std::vector<Mover> ms = seven_at_rest(13);
  const Eigen::Vector2d home = ms[2].c0;
  for (int f = 0; f < 8; ++f) {
    std::vector<Mover> shown = ms;
    if (f == 1)
      shown[2].c0 = home + Eigen::Vector2d(0, 230); // a 230 px jump
    else if (f >= 2)
      shown[2].c0 = home + Eigen::Vector2d(0, 230);
    if (f == 2)
      shown.erase(shown.begin() + 2); // hidden for one frame
    const RenderedView v = render_view(moving_scene(shown, 0, "", 300 + f), 0);
    TrackerStats st;
    const ViewDetections d = tracker.track(v.image, &st);
    printf("frame %d: full scan %s, lost %d, reacquired %d, found %zu\n", f,
           to_string(st.full_scan), st.lost, st.reacquired, d.targets.size());
    if (f == 1) {
      EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kLoss);
      EXPECT_EQ(st.lost, 1);
      EXPECT_EQ(st.reacquired, 1);
      EXPECT_EQ(d.targets.size(), 7u);
    }
    if (f == 2) { // not there: lost, the full scan finds it nowhere
      EXPECT_EQ(st.lost, 1);
      EXPECT_EQ(st.reacquired, 0);
      EXPECT_EQ(d.targets.size(), 6u);
    }
    if (f == 3) { // back, untracked until the periodic scan of frame 6
      EXPECT_EQ(d.targets.size(), 6u);
    }
    if (f == 6) {
      EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kPeriod);
      EXPECT_EQ(d.targets.size(), 7u);
    }
    for (const auto &t : v.truth) {
      const TruthMatch m = match_truth(t, d);
      if (m.found) {
        EXPECT_EQ(m.id, t.id);
      }
    }
    EXPECT_EQ(unmatched_detections(v.truth, d), 0);
  }
}

// A target that enters the view is found by the next full scan and then
// tracked; watching for changes, in the frame it appears.
TEST(Tracker, EnteringTargetFoundByNextFullScan) {
  const Detector det(Catalog::thesis_default());
  const std::vector<Mover> ms = seven_at_rest(17);
  std::vector<RenderedView> views;
  for (int f = 0; f < 11; ++f) {
    std::vector<Mover> shown = ms;
    if (f < 6)
      shown.pop_back(); // the seventh enters at frame 6
    views.push_back(render_view(moving_scene(shown, 0, "", 400 + f), 0));
  }
  for (const bool watch : {false, true}) {
    TrackerOptions to;
    to.full_scan_period = 5;
    to.watch_changes = watch;
    Tracker tracker(det, to);
    for (int f = 0; f < 11; ++f) {
      const RenderedView &v = views[f];
      TrackerStats st;
      const ViewDetections d = tracker.track(v.image, &st);
      // Full scans at frames 0, 5 and 10.
      const size_t want = f < 6 ? 6 : watch || f == 10 ? 7 : 6;
      EXPECT_EQ(d.targets.size(), want) << "frame " << f << " watch " << watch;
      if (f == (watch ? 6 : 10)) {
        EXPECT_EQ(st.new_targets, 1) << "watch " << watch;
      }
      if (watch && f == 6) {
        EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kNone);
        EXPECT_EQ(st.watch_regions, 1);
      }
      for (const auto &t : v.truth) {
        const TruthMatch m = match_truth(t, d);
        if (m.found) {
          EXPECT_EQ(m.id, t.id);
        }
      }
    }
  }
}

// Seven targets moving up to 30 px and 5 deg per frame, some tilting, on a
// photograph: every target whose card is in view is found in every frame,
// with its id, and nothing else is reported.
TEST(Tracker, MovingSequenceFindsEveryTarget) {
  const Detector det(Catalog::thesis_default());
  TrackerOptions to;
  to.full_scan_period = 30;
  Tracker tracker(det, to);
  // Up and down by up to 100 px, sideways by 30 px (the cards never
  // overlap): peak speeds 29, 25, 21, 17, 13, 27 and 7 px per frame.
  std::vector<Mover> ms = seven_at_rest(19);
  const double speeds[7] = {28, 24, 20, 16, 12, 26, 6};
  for (int i = 0; i < 7; ++i) {
    Mover &m = ms[i];
    m.omega = speeds[i] / 100;
    m.omega_x = 0.21;
    m.amp = Eigen::Vector2d(30, 100);
    m.z = 1100 + 25 * i;
    m.phase = i;
    m.turn_rate = i % 3 == 0 ? 5 : i % 3 == 1 ? -3 : 1;
    m.tilt_amp = i % 2 ? 35 : 0;
  }
  const int frames = std::max(8, 48 / kInstrumentedDivisor);
  int in_view = 0, found = 0, wrong = 0, extra = 0, full = 0;
  for (int f = 0; f < frames; ++f) {
    const RenderedView v =
        render_view(moving_scene(ms, f, "stuff.jpg", 500 + f), 0);
    TrackerStats st;
    const ViewDetections d = tracker.track(v.image, &st);
    full += st.full_scan != TrackerStats::FullScan::kNone;
    for (const auto &t : v.truth) {
      const TruthMatch m = match_truth(t, d);
      if (m.found && m.id != t.id)
        ++wrong;
      if (!card_in_view(t, TargetGeometry{}, v.image.size()))
        continue;
      ++in_view;
      found += m.found;
      if (!m.found)
        ADD_FAILURE() << "frame " << f << ": id " << t.id << " not found";
    }
    extra += unmatched_detections(v.truth, d);
  }
  printf("%d frames (%d full): found %d of %d in view, %d wrong ids, %d "
         "extra\n",
         frames, full, found, in_view, wrong, extra);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(extra, 0);
  EXPECT_GE(found, 0.999 * in_view);
}

// The counts of a detection that must not depend on the threads.
void expect_same_counts(const DetectorStats &a, const DetectorStats &b,
                        const char *what, int frame) {
  EXPECT_EQ(a.seeds, b.seeds) << what << " frame " << frame;
  EXPECT_EQ(a.seeds_already_traced, b.seeds_already_traced) << what;
  EXPECT_EQ(a.edge_points, b.edge_points) << what;
  EXPECT_EQ(a.segments, b.segments) << what;
  EXPECT_EQ(a.stripe_candidates, b.stripe_candidates) << what;
  EXPECT_EQ(a.hypotheses, b.hypotheses) << what;
  EXPECT_EQ(a.quick_rejected, b.quick_rejected) << what;
  EXPECT_EQ(a.rejections, b.rejections) << what << " frame " << frame;
  EXPECT_EQ(a.targets, b.targets) << what;
}

void expect_same_detections(const ViewDetections &x, const ViewDetections &y,
                            int frame, int &compared) {
  ASSERT_EQ(x.targets.size(), y.targets.size()) << "frame " << frame;
  for (size_t i = 0; i < x.targets.size(); ++i) {
    EXPECT_EQ(x.targets[i].id, y.targets[i].id);
    EXPECT_EQ(x.targets[i].score, y.targets[i].score);
    for (int k = 0; k < 8; ++k)
      EXPECT_EQ(x.targets[i].vertices_px[k], y.targets[i].vertices_px[k])
          << "frame " << frame << " target " << i << " vertex " << k;
    ++compared;
  }
  EXPECT_EQ(x.unidentified.size(), y.unidentified.size());
}

// The same detections, in the same order, and the same counts with two
// and three threads as with one: full detection and tracking of a moving
// sequence, on a photograph and with lens distortion corrected (each
// thread its crop's lens).
TEST(Tracker, ThreadsGiveTheSameAnswer) {
  std::vector<Mover> ms = seven_at_rest(23);
  for (int i = 0; i < 7; ++i) {
    ms[i].omega = 0.1 + 0.02 * i;
    ms[i].omega_x = 0.17;
    ms[i].amp = Eigen::Vector2d(20, 60);
    ms[i].turn_rate = i % 2 ? 3 : -2;
  }
  for (const bool distorted : {false, true}) {
    DetectorOptions o1;
    if (distorted)
      o1.camera = test_camera(true);
    DetectorOptions o2 = o1, o3 = o1;
    o2.threads = 2;
    o3.threads = 3;
    const Detector d1(Catalog::thesis_default(), o1),
        d2(Catalog::thesis_default(), o2), d3(Catalog::thesis_default(), o3);
    TrackerOptions to;
    to.full_scan_period = 5;
    Tracker t1(d1, to), t2(d2, to);
    int compared = 0, tracked = 0;
    const int frames = std::max(4, 12 / kInstrumentedDivisor);
    for (int f = 0; f < frames; ++f) {
      Scene s = moving_scene(ms, f, "board.jpg", 900 + f);
      if (distorted)
        s.cameras[0].intrinsics = test_camera(true);
      const RenderedView v = render_view(s, 0);
      DetectionEvidence e1, e2;
      TrackerStats ts1, ts2;
      const ViewDetections a = t1.track(v.image, &ts1, &e1);
      const ViewDetections b = t2.track(v.image, &ts2, &e2);
      tracked += ts1.full_scan == TrackerStats::FullScan::kNone;
      EXPECT_EQ(ts1.full_scan, ts2.full_scan);
      expect_same_counts(ts1.detector, ts2.detector, "tracked", f);
      expect_same_detections(a, b, f, compared);
      DetectorStats s1, s2, s3;
      const ViewDetections fa = d1.detect(v.image, &s1),
                           fb = d2.detect(v.image, &s2),
                           fc = d3.detect(v.image, &s3);
      expect_same_counts(s1, s2, "2 threads", f);
      expect_same_counts(s1, s3, "3 threads", f);
      expect_same_detections(fa, fb, f, compared);
      expect_same_detections(fa, fc, f, compared);
      ASSERT_EQ(e1.targets.size(), e2.targets.size());
      for (size_t i = 0; i < e1.targets.size(); ++i)
        EXPECT_EQ(e1.targets[i].dark_dn, e2.targets[i].dark_dn);
    }
    printf("%s: %d detections compared over %d frames (%d tracked), "
           "identical\n",
           distorted ? "distorted" : "plain lens", compared, frames, tracked);
    EXPECT_GE(compared, 3 * 6 * frames);
    EXPECT_GT(tracked, 0);
  }
}

// A hypothesis budget that ends within the frame cuts it where one thread
// does, with two.
TEST(Tracker, ThreadsKeepTheHypothesisBudget) {
  const RenderedView v =
      render_view(moving_scene(seven_at_rest(5), 0, "fruits.jpg", 77), 0);
  for (int budget : {5, 30, 100}) {
    DetectorOptions o1;
    o1.max_hypotheses = budget;
    DetectorOptions o2 = o1;
    o2.threads = 2;
    DetectorStats s1, s2;
    int compared = 0;
    const ViewDetections a =
        Detector(Catalog::thesis_default(), o1).detect(v.image, &s1);
    const ViewDetections b =
        Detector(Catalog::thesis_default(), o2).detect(v.image, &s2);
    EXPECT_TRUE(s1.hypotheses_truncated) << budget;
    EXPECT_EQ(s1.hypotheses_truncated, s2.hypotheses_truncated);
    expect_same_counts(s1, s2, "budget", budget);
    expect_same_detections(a, b, budget, compared);
  }
}

TEST(Tracker, BadInput) {
  const Detector det(Catalog::thesis_default());
  TrackerOptions bad;
  bad.full_scan_period = 0;
  EXPECT_THROW(Tracker(det, bad), Error);
  EXPECT_THROW(Tracker(std::shared_ptr<const Detector>()), Error);
  Tracker tracker(det);
  EXPECT_THROW(tracker.track(cv::Mat()), Error);
  // A new frame size starts afresh.
  TrackerStats st;
  tracker.track(cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), &st);
  EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kFirst);
  tracker.track(cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), &st);
  EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kNone);
  tracker.track(cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)), &st);
  EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kFirst);
  tracker.reset();
  tracker.track(cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)), &st);
  EXPECT_EQ(st.full_scan, TrackerStats::FullScan::kFirst);
}

} // namespace
} // namespace poscom
