// poscom-bench: renders 1280x1024 GRAY8 frames with seven targets on real
// photographs, times the detector single-threaded (median and p99 ms per frame,
// time per stage) and, where available, AprilTag (tag36h11) and OpenCV aruco
// (DICT_APRILTAG_36h11) on frames with seven of their markers at the same
// size on the same backgrounds. --video times a moving sequence: tracking
// (poscom/detect/tracker.h) against full detection of every frame and the
// two marker detectors (which have no tracking).
#include "bench_scenes.h"
#include "cli_args.h"
#include "poscom/core/catalog.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/tracker.h"
#include "poscom/render/scene.h"
#include "progress.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <opencv2/aruco.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#ifdef POSCOM_HAVE_APRILTAG
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;
using namespace poscom;

const ToolInfo kInfo = {
    "poscom-bench", "[options]",
    "Times the detector, single-threaded, on rendered 1280x1024 GRAY8 frames "
    "(--size for another size) "
    "with seven targets on real photographs and on the plain background of "
    "the demo cell: median and p99 ms per frame and the mean time per stage. "
    "Where available it times AprilTag (tag36h11) and OpenCV aruco "
    "(DICT_APRILTAG_36h11) on frames with seven of their markers at the same "
    "size on the same backgrounds. The default run takes about 30 s on one "
    "core; progress goes to stderr when it is a terminal. With --video it "
    "times a rendered sequence of moving targets instead: tracking against "
    "full detection of every frame (about 90 s for 300 frames).",
    "poscom-bench --frames 20 --only-ours",
    "0 done; 1 the frames could not be rendered (e.g. a photograph missing "
    "from --photo-dir); 2 a usage error (one line naming the option)."};

struct Args {
  int frames = 0; // 0: the mode's default
  std::string photo_dir = "/usr/share/doc/opencv-doc/examples/data";
  bool only_ours = false;
  bool video = false;
  int full_scan_period = 0; // 0: the sweep
  int threads = 1;
  int width = 1280, height = 1024; // cold frames only
};

std::vector<Option> options(Args &a) {
  return {
      {"--frames", "N",
       "frames per timed set, 2..100000 (default: 60; 300 with --video)",
       [&](ArgReader &r) { a.frames = r.integer(2, 100000); }},
      {"--photo-dir", "DIR",
       "folder with the background photographs building.jpg, home.jpg, "
       "stuff.jpg, board.jpg, fruits.jpg (default: "
       "/usr/share/doc/opencv-doc/examples/data, package opencv-doc)",
       [&](ArgReader &r) { a.photo_dir = r.value(); }},
      {"--only-ours", "",
       "time only our detector, not AprilTag and aruco (default: all)",
       [&](ArgReader &) { a.only_ours = true; }},
      {"--video", "",
       "time a moving sequence: seven targets moving up to 30 px and 5 deg "
       "per frame, one leaving and one entering the view; tracking with "
       "full scans every 5, 10, 30 and 100 frames (and 10 without the "
       "change watch), full detection of every frame, AprilTag and aruco",
       [&](ArgReader &) { a.video = true; }},
      {"--full-scan-period", "N",
       "with --video: time tracking with this full-scan period only, "
       "1..100000 (default: the four above)",
       [&](ArgReader &r) { a.full_scan_period = r.integer(1, 100000); }},
      {"--threads", "N",
       "also time our detector with N threads (DetectorOptions::threads, "
       "poscomdetect threads=), side by side with one: full frames and, "
       "with --video, tracking with full scans every 10 frames and full "
       "detection; 1..64 (default: 1, one thread only)",
       [&](ArgReader &r) { a.threads = r.integer(1, 64); }},
      {"--size", "WxH",
       "frame size of the cold-frame timing, 64x64..8192x8192, the "
       "cameras' focal length scaled with the width, so the targets fill "
       "the same part of the view (default: 1280x1024; --video is always "
       "1280x1024)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         int w = 0, h = 0;
         char x = 0, rest = 0;
         if (std::sscanf(v.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 ||
             x != 'x' || w < 64 || h < 64 || w > 8192 || h > 8192)
           throw UsageError(r.arg() + ": '" + v +
                            "' is not WxH within 64x64..8192x8192");
         a.width = w;
         a.height = h;
       }},
  };
}

double pct_of(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::min(v.size() - 1, size_t(p * v.size()))];
}

// CPU time of this thread: on a shared machine wall time also counts the
// time other processes had the core.
// CPU time of the whole process: with --threads the detector's own
// threads count too (the bench itself runs on one).
double cpu_ms_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Timing {
  std::vector<double> ms, cpu_ms; // wall and thread CPU time per frame
  double found = 0;
  double median() const { return pct(0.5); }
  double pct(double p) const { return pct_of(ms, p); }
  double cpu_pct(double p) const { return pct_of(cpu_ms, p); }
  void add(Clock::time_point t0, double cpu0) {
    ms.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    cpu_ms.push_back(cpu_ms_now() - cpu0);
  }
};

Timing time_frames(const std::vector<cv::Mat> &frames,
                   const std::function<int(const cv::Mat &)> &detect) {
  Timing t;
  detect(frames[0]); // warm-up: caches, lazy tables
  for (const cv::Mat &f : frames) {
    const auto t0 = Clock::now();
    const double cpu0 = cpu_ms_now();
    t.found += detect(f);
    t.add(t0, cpu0);
  }
  t.found /= frames.size();
  return t;
}

void print(const char *name, const Timing &t, const Timing *ours) {
  printf("%-28s median %7.3f ms  p99 %7.3f ms  found %.2f/7 per frame", name,
         t.median(), t.pct(0.99), t.found);
  if (ours)
    printf("  (%.1fx ours)", t.median() / ours->median());
  printf("\n");
}

// Times our detector on `frames` and prints the median and the stages.
Timing time_ours(const Detector &det, const std::vector<cv::Mat> &frames,
                 const char *label, Progress *progress) {
  progress->phase(std::string("timing ") + label, 0);
  DetectorStats sum{};
  int calls = 0, truncated = 0;
  const Timing t = time_frames(frames, [&](const cv::Mat &img) {
    DetectorStats st;
    const int k = static_cast<int>(det.detect(img, &st).targets.size());
    sum.coarse_ms += st.coarse_ms;
    sum.fine_ms += st.fine_ms;
    sum.graph_ms += st.graph_ms;
    sum.verify_ms += st.verify_ms;
    sum.seeds += st.seeds;
    sum.segments += st.segments;
    sum.hypotheses += st.hypotheses;
    sum.quick_rejected += st.quick_rejected;
    truncated += st.graph_truncated || st.hypotheses_truncated;
    ++calls;
    return k;
  });
  progress->finish();
  print(label, t, nullptr);
  printf("  per stage (mean ms): coarse %.3f  fine %.3f  graph %.3f  "
         "verify %.3f;  seeds %.0f  segments %.0f  hypotheses %.0f (%.0f "
         "past the quick check)%s\n",
         sum.coarse_ms / calls, sum.fine_ms / calls, sum.graph_ms / calls,
         sum.verify_ms / calls, double(sum.seeds) / calls,
         double(sum.segments) / calls, double(sum.hypotheses) / calls,
         double(sum.hypotheses - sum.quick_rejected) / calls,
         truncated ? ("; a work bound reached in " + std::to_string(truncated) +
                      " frames")
                         .c_str()
                   : "");
  return t;
}

// The three frame sets: ours on photographs, markers on the same
// photographs, ours on the plain background.
struct FrameSets {
  std::vector<cv::Mat> ours, tags, plain;
};

FrameSets render_frames(const Args &a) {
  FrameSets s;
  const auto markers = marker_images(cv::aruco::DICT_APRILTAG_36h11);
  Progress progress("poscom-bench", "rendering frames", a.frames);
  for (int f = 0; f < a.frames; ++f) {
    progress.update(f);
    s.ours.push_back(
        render_view(bench_scene(f, a.photo_dir, nullptr, a.width, a.height), 0)
            .image);
    s.tags.push_back(
        render_view(bench_scene(f, a.photo_dir, &markers, a.width, a.height), 0)
            .image);
    s.plain.push_back(
        render_view(bench_scene(f, "", nullptr, a.width, a.height), 0).image);
  }
  return s;
}

void time_others(const FrameSets &s, const Timing &t_ours) {
  Progress progress("poscom-bench", "timing opencv aruco", 0);
  const auto dict =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  const auto params = cv::aruco::DetectorParameters::create();
  const Timing t_aruco = time_frames(s.tags, [&](const cv::Mat &img) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(img, dict, corners, ids, params);
    return static_cast<int>(ids.size());
  });
  progress.finish();
  print("opencv aruco APRILTAG_36h11", t_aruco, &t_ours);
#ifdef POSCOM_HAVE_APRILTAG
  progress.phase("timing apriltag", 0);
  apriltag_family_t *tf = tag36h11_create();
  apriltag_detector_t *td = apriltag_detector_create();
  apriltag_detector_add_family(td, tf);
  td->nthreads = 1;
  const Timing t_april = time_frames(s.tags, [&](const cv::Mat &img) {
    image_u8_t im = {img.cols, img.rows, static_cast<int>(img.step[0]),
                     img.data};
    zarray_t *dets = apriltag_detector_detect(td, &im);
    const int k = zarray_size(dets);
    apriltag_detections_destroy(dets);
    return k;
  });
  progress.finish();
  char name[64];
  snprintf(name, sizeof name, "apriltag tag36h11 (decim %.0f)",
           td->quad_decimate);
  print(name, t_april, &t_ours);
  apriltag_detector_destroy(td);
  tag36h11_destroy(tf);
#else
  printf("apriltag: not built (libapriltag not found)\n");
#endif
}

struct VideoFrames {
  std::vector<cv::Mat> ours, tags;
  std::vector<std::vector<TargetTruth>> truth;
  std::vector<std::vector<char>> in_view; // per card
};

VideoFrames render_video(const VideoPlan &plan, const Args &a, bool with_tags) {
  VideoFrames v;
  const auto markers = marker_images(cv::aruco::DICT_APRILTAG_36h11, 8);
  Progress progress("poscom-bench", "rendering the sequence", a.frames);
  const TargetGeometry g;
  for (int f = 0; f < a.frames; ++f) {
    progress.update(f);
    RenderedView r = render_view(video_scene(plan, f, a.photo_dir, nullptr), 0);
    v.in_view.emplace_back();
    for (const auto &t : r.truth)
      v.in_view.back().push_back(card_in_view(t, g, r.image.size()));
    v.truth.push_back(std::move(r.truth));
    v.ours.push_back(std::move(r.image));
    if (with_tags)
      v.tags.push_back(
          render_view(video_scene(plan, f, a.photo_dir, &markers), 0).image);
  }
  return v;
}

// One detector's answers on the sequence: (id, centre) per frame.
using Answers = std::vector<std::vector<std::pair<int, Eigen::Vector2d>>>;

struct VideoOutcome {
  double found_per_frame = 0;
  long in_view = 0, in_view_found = 0, wrong = 0, extra = 0;
  int entering_delay = -1; // frames from fully in view to found; -1 never
  char first_extra[64] = "";
};

// Matched to the truth by centre (10 px), also where the truth calls a
// card out of view (its stripes a pixel from the edge, still found);
// `id_of(card)` is the id the detector should report for a card.
VideoOutcome score(const Answers &ans, const VideoFrames &v,
                   const std::function<int(int)> &id_of) {
  VideoOutcome o;
  int entering_in_view = -1;
  long reported = 0;
  for (size_t f = 0; f < ans.size(); ++f) {
    reported += static_cast<long>(ans[f].size());
    std::vector<char> used(ans[f].size(), 0);
    for (int c = 0; c < kVideoCards; ++c) {
      const TargetTruth &t = v.truth[f][c];
      int hit = -1;
      for (size_t k = 0; k < ans[f].size(); ++k)
        if (!used[k] && t.facing && t.center_px.allFinite() &&
            (ans[f][k].second - t.center_px).norm() <= 10)
          hit = static_cast<int>(k);
      if (hit >= 0) {
        used[hit] = 1;
        o.wrong += ans[f][hit].first != id_of(c);
      }
      if (!v.in_view[f][c])
        continue;
      ++o.in_view;
      o.in_view_found += hit >= 0 && ans[f][hit].first == id_of(c);
      if (c == kEntering && entering_in_view < 0)
        entering_in_view = static_cast<int>(f);
      if (c == kEntering && hit >= 0 && o.entering_delay < 0)
        o.entering_delay = static_cast<int>(f) - entering_in_view;
    }
    for (size_t k = 0; k < used.size(); ++k)
      if (!used[k] && o.extra++ == 0)
        snprintf(o.first_extra, sizeof o.first_extra,
                 " (first: frame %zu id %d at %.0f, %.0f)", f, ans[f][k].first,
                 ans[f][k].second.x(), ans[f][k].second.y());
  }
  o.found_per_frame = double(reported) / ans.size();
  return o;
}

void print_video(const char *name, const Timing &t, const VideoOutcome &o) {
  char entering[32] = "never found";
  if (o.entering_delay >= 0)
    snprintf(entering, sizeof entering, "after %d frames", o.entering_delay);
  printf("%s\n  median %.3f ms (CPU %.3f)  p99 %.3f ms (CPU %.3f)  found "
         "%.2f/frame  in view %.2f %% (%ld/%ld)  entering target %s  wrong "
         "ids %ld  extra %ld%s\n",
         name, t.median(), t.cpu_pct(0.5), t.pct(0.99), t.cpu_pct(0.99),
         o.found_per_frame, 100.0 * o.in_view_found / std::max(1L, o.in_view),
         o.in_view_found, o.in_view, entering, o.wrong, o.extra, o.first_extra);
}

Answers ours_answers(const std::vector<ViewDetections> &d) {
  Answers a;
  for (const auto &v : d) {
    a.emplace_back();
    for (const auto &t : v.targets)
      a.back().emplace_back(t.id, t.center_px);
  }
  return a;
}

int video_id(int card) {
  return Catalog::thesis_default()
      .entries()[card == kEntering ? kLeaving : card]
      .id;
}

void time_tracking(const Detector &det, const VideoFrames &v, int period,
                   bool watch, Progress *progress) {
  char name[96];
  snprintf(name, sizeof name, "poscom tracking, full scan every %d%s", period,
           watch ? "" : ", no change watch");
  progress->phase(std::string("timing ") + name, 0);
  TrackerOptions to;
  to.full_scan_period = period;
  to.watch_changes = watch;
  {
    Tracker warm(det, to); // caches, lazy tables
    for (size_t f = 0; f < std::min<size_t>(3, v.ours.size()); ++f)
      warm.track(v.ours[f]);
  }
  Tracker tracker(det, to);
  Timing t, tr; // all frames, tracked frames
  std::vector<ViewDetections> out;
  int full[4] = {0, 0, 0, 0};
  long lost = 0, reacquired = 0, regions = 0, wide = 0, watched = 0;
  int watch_skipped = 0;
  double watch_ms = 0;
  double area = 0;
  DetectorStats stage{};
  for (const cv::Mat &f : v.ours) {
    TrackerStats st;
    const auto t0 = Clock::now();
    const double cpu0 = cpu_ms_now();
    out.push_back(tracker.track(f, &st));
    t.add(t0, cpu0);
    ++full[static_cast<int>(st.full_scan)];
    if (st.full_scan == TrackerStats::FullScan::kNone) {
      tr.ms.push_back(t.ms.back());
      tr.cpu_ms.push_back(t.cpu_ms.back());
      regions += st.regions;
      wide += st.wide_regions;
      watched += st.watch_regions;
      watch_skipped += st.watch_skipped;
      watch_ms += st.watch_ms;
      area += st.region_area_fraction;
      stage.coarse_ms += st.detector.coarse_ms;
      stage.fine_ms += st.detector.fine_ms;
      stage.graph_ms += st.detector.graph_ms;
      stage.verify_ms += st.detector.verify_ms;
    }
    lost += st.lost;
    reacquired += st.reacquired;
  }
  progress->finish();
  print_video(name, t, score(ours_answers(out), v, video_id));
  const double n = std::max<size_t>(1, tr.ms.size());
  printf("  tracked frames %zu: median %.3f ms (CPU %.3f), p99 %.3f ms (CPU "
         "%.3f); %.2f regions "
         "(%.2f wide) %.1f %% of the frame; coarse %.3f fine %.3f graph "
         "%.3f verify %.3f ms\n",
         tr.ms.size(), tr.median(), tr.cpu_pct(0.5), tr.pct(0.99),
         tr.cpu_pct(0.99), regions / n, wide / n, 100 * area / n,
         stage.coarse_ms / n, stage.fine_ms / n, stage.graph_ms / n,
         stage.verify_ms / n);
  printf("  full scans: %d first, %d period, %d loss; lost %ld, re-acquired "
         "%ld; changed regions detected %ld, frames with too much change "
         "%d; comparison %.3f ms per tracked frame\n",
         full[1], full[2], full[3], lost, reacquired, watched, watch_skipped,
         watch_ms / n);
}

void time_full(const Detector &det, const VideoFrames &v, Progress *progress) {
  progress->phase("timing full detection", 0);
  std::vector<ViewDetections> out;
  const Timing t = time_frames(v.ours, [&](const cv::Mat &img) {
    out.push_back(det.detect(img));
    return static_cast<int>(out.back().targets.size());
  });
  out.erase(out.begin()); // the warm-up
  progress->finish();
  print_video("poscom full detection every frame", t,
              score(ours_answers(out), v, video_id));
}

int run_video(const Args &a) {
  const VideoPlan plan = video_plan(a.frames);
  const VideoFrames v = render_video(plan, a, !a.only_ours);
  const Detector det(Catalog::thesis_default());
  printf("%d frames 1280x1024 GRAY8, seven targets moving up to 28 px and 5 "
         "deg per frame (four tilting), one leaving from frame %d, one "
         "entering from frame %d; photographs behind, single thread%s\n",
         a.frames, plan.leave_start, plan.enter_start,
         a.threads > 1 ? " unless said" : "");
  fflush(stdout);
  Progress progress("poscom-bench", "timing", 0);
  time_full(det, v, &progress);
  std::vector<int> periods = {5, 10, 30, 100};
  if (a.full_scan_period > 0)
    periods = {a.full_scan_period};
  for (int p : periods)
    time_tracking(det, v, p, true, &progress);
  time_tracking(det, v, periods.size() > 1 ? 10 : periods[0], false, &progress);
  if (a.threads > 1) {
    DetectorOptions threaded;
    threaded.threads = a.threads;
    const Detector det_n(Catalog::thesis_default(), threaded);
    printf("with %d threads:\n", a.threads);
    time_full(det_n, v, &progress);
    time_tracking(det_n, v, periods.size() > 1 ? 10 : periods[0], true,
                  &progress);
  }
  if (a.only_ours)
    return 0;
  // The markers carry ids 0..7, card i marker i.
  auto marker_id = [](int card) { return card; };
  {
    progress.phase("timing opencv aruco", 0);
    const auto dict =
        cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
    const auto params = cv::aruco::DetectorParameters::create();
    Answers ans;
    const Timing t = time_frames(v.tags, [&](const cv::Mat &img) {
      std::vector<std::vector<cv::Point2f>> corners;
      std::vector<int> ids;
      cv::aruco::detectMarkers(img, dict, corners, ids, params);
      ans.emplace_back();
      for (size_t k = 0; k < ids.size(); ++k) {
        Eigen::Vector2d c = Eigen::Vector2d::Zero();
        for (const auto &p : corners[k])
          c += Eigen::Vector2d(p.x, p.y) / 4;
        ans.back().emplace_back(ids[k], c);
      }
      return static_cast<int>(ids.size());
    });
    ans.erase(ans.begin());
    progress.finish();
    print_video("aruco APRILTAG_36h11 (no tracking)", t,
                score(ans, v, marker_id));
  }
#ifdef POSCOM_HAVE_APRILTAG
  progress.phase("timing apriltag", 0);
  apriltag_family_t *tf = tag36h11_create();
  apriltag_detector_t *td = apriltag_detector_create();
  apriltag_detector_add_family(td, tf);
  td->nthreads = 1;
  Answers ans;
  const Timing t = time_frames(v.tags, [&](const cv::Mat &img) {
    image_u8_t im = {img.cols, img.rows, static_cast<int>(img.step[0]),
                     img.data};
    zarray_t *dets = apriltag_detector_detect(td, &im);
    ans.emplace_back();
    for (int k = 0; k < zarray_size(dets); ++k) {
      apriltag_detection_t *d;
      zarray_get(dets, k, &d);
      ans.back().emplace_back(d->id, Eigen::Vector2d(d->c[0], d->c[1]));
    }
    const int n = zarray_size(dets);
    apriltag_detections_destroy(dets);
    return n;
  });
  ans.erase(ans.begin());
  progress.finish();
  print_video("apriltag tag36h11 (no tracking)", t, score(ans, v, marker_id));
  apriltag_detector_destroy(td);
  tag36h11_destroy(tf);
#else
  printf("apriltag: not built (libapriltag not found)\n");
#endif
  return 0;
}

int run(int argc, char **argv) {
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return 0;
  cv::setNumThreads(0);
  if (a.frames == 0)
    a.frames = a.video ? 300 : 60;
  if (a.video)
    return run_video(a);
  const FrameSets s = render_frames(a);
  const Detector det(Catalog::thesis_default());
  printf("%d frames %dx%d GRAY8, seven targets, single thread%s\n", a.frames,
         a.width, a.height, a.threads > 1 ? " unless said" : "");
  fflush(stdout);
  Timing t_ours;
  {
    Progress progress("poscom-bench", "timing poscom", 0);
    t_ours = time_ours(det, s.ours, "poscom on photographs", &progress);
    time_ours(det, s.plain, "poscom on plain background", &progress);
    // The cost of looking for saturated targets (a second pass on frames
    // with clipped pixels), side by side in the same run.
    DetectorOptions no_saturated;
    no_saturated.report_saturated = false;
    time_ours(Detector(Catalog::thesis_default(), no_saturated), s.ours,
              "poscom on photographs, saturated targets not sought", &progress);
    if (a.threads > 1) {
      DetectorOptions threaded;
      threaded.threads = a.threads;
      const Detector det_n(Catalog::thesis_default(), threaded);
      const std::string ph =
          "poscom on photographs, " + std::to_string(a.threads) + " threads";
      const std::string pl = "poscom on plain background, " +
                             std::to_string(a.threads) + " threads";
      time_ours(det_n, s.ours, ph.c_str(), &progress);
      time_ours(det_n, s.plain, pl.c_str(), &progress);
    }
  }
  if (!a.only_ours)
    time_others(s, t_ours);
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-bench", [&] { return run(argc, argv); });
}
