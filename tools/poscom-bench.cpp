// poscom-bench: renders 1280x1024 GRAY8 frames with seven targets on real
// photographs, times the detector single-threaded (median and p99 ms per frame,
// time per stage) and, where available, AprilTag (tag36h11) and OpenCV aruco
// (DICT_APRILTAG_36h11) on frames with seven of their markers at the same
// size on the same backgrounds.
#include "cli_args.h"
#include "poscom/core/catalog.h"
#include "poscom/core/facing_pose.h"
#include "poscom/detect/detector.h"
#include "poscom/render/scene.h"
#include "progress.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <opencv2/aruco.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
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
    "with seven targets on real photographs and on the plain background of "
    "the demo cell: median and p99 ms per frame and the mean time per stage. "
    "Where available it times AprilTag (tag36h11) and OpenCV aruco "
    "(DICT_APRILTAG_36h11) on frames with seven of their markers at the same "
    "size on the same backgrounds. The default run takes about 30 s on one "
    "core; progress goes to stderr when it is a terminal.",
    "poscom-bench --frames 20 --only-ours",
    "0 done; 1 the frames could not be rendered (e.g. a photograph missing "
    "from --photo-dir); 2 a usage error (one line naming the option)."};

struct Args {
  int frames = 60;
  std::string photo_dir = "/usr/share/doc/opencv-doc/examples/data";
  bool only_ours = false;
};

std::vector<Option> options(Args &a) {
  return {
      {"--frames", "N", "frames per timed set, 2..100000 (default: 60)",
       [&](ArgReader &r) { a.frames = r.integer(2, 100000); }},
      {"--photo-dir", "DIR",
       "folder with the background photographs building.jpg, home.jpg, "
       "stuff.jpg, board.jpg, fruits.jpg (default: "
       "/usr/share/doc/opencv-doc/examples/data, package opencv-doc)",
       [&](ArgReader &r) { a.photo_dir = r.value(); }},
      {"--only-ours", "",
       "time only our detector, not AprilTag and aruco (default: all)",
       [&](ArgReader &) { a.only_ours = true; }},
  };
}

const char *const kBackgrounds[] = {"building.jpg", "home.jpg", "stuff.jpg",
                                    "board.jpg", "fruits.jpg"};

Eigen::Isometry3d card_pose(const Eigen::Vector3d &p, double inplane_rad,
                            double tilt_rad, double axis_rad) {
  // Facing the cameras, then tilted about an axis in the image plane.
  Eigen::Isometry3d T = facing_pose(p, inplane_rad * 180 / M_PI);
  const Eigen::Vector3d axis(std::cos(axis_rad), std::sin(axis_rad), 0);
  T.linear() =
      Eigen::AngleAxisd(tilt_rad, axis).toRotationMatrix() * T.linear();
  return T;
}

// A card texture with one marker as wide as the two-stripe pattern (2w + g).
cv::Mat marker_texture(const cv::Mat &marker, const TargetGeometry &g,
                       double mm_per_px) {
  const int cols = static_cast<int>(
      std::lround((g.total_width_mm() + 2 * g.margin_mm) / mm_per_px));
  const int rows = static_cast<int>(
      std::lround((g.stripe_length_mm + 2 * g.margin_mm) / mm_per_px));
  cv::Mat tex(rows, cols, CV_8UC1, cv::Scalar(217)); // reflectance 0.85
  const int side =
      static_cast<int>(std::lround(g.total_width_mm() / mm_per_px));
  cv::Mat m;
  cv::resize(marker, m, cv::Size(side, side), 0, 0, cv::INTER_NEAREST);
  m = m * (217.0 / 255.0) + 10; // black ink ~0.04, white card 0.85
  m.copyTo(tex(cv::Rect((cols - side) / 2, (rows - side) / 2, side, side)));
  return tex;
}

// photo_dir empty: the renderer's plain background (the cell of the demo).
Scene bench_scene(int frame, const std::string &photo_dir,
                  const std::vector<cv::Mat> *markers) {
  Scene s;
  RenderCamera cam;
  cam.intrinsics.width = 1280;
  cam.intrinsics.height = 1024;
  cam.intrinsics.K << 1500, 0, 639.5, 0, 1500, 511.5, 0, 0, 1;
  s.cameras = {cam};
  std::mt19937_64 rng(1000 + frame);
  std::uniform_real_distribution<double> u(0, 1);
  const Catalog cat = Catalog::thesis_default();
  for (int i = 0; i < 7; ++i) {
    const double gx = i < 4 ? -0.3 + 0.2 * i : -0.2 + 0.2 * (i - 4);
    const double gy = i < 4 ? -0.15 : 0.17, z = 1100 + 200 * u(rng);
    RenderTarget t;
    t.id = cat.entries()[i].id;
    t.ratio = cat.entries()[i].ratio;
    t.T_world_target = card_pose({gx * z, gy * z, z}, 2 * M_PI * u(rng),
                                 0.7 * u(rng), 2 * M_PI * u(rng));
    if (markers) {
      t.texture = marker_texture((*markers)[i], t.geometry, 0.25);
      t.texture_mm_per_px = 0.25;
    }
    s.targets.push_back(t);
  }
  if (!photo_dir.empty())
    s.conditions.background_image =
        photo_dir + "/" + kBackgrounds[frame % std::size(kBackgrounds)];
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 2.0;
  s.conditions.seed = 50 + frame;
  return s;
}

struct Timing {
  std::vector<double> ms;
  double found = 0;
  double median() const { return pct(0.5); }
  double pct(double p) const {
    std::vector<double> v = ms;
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[std::min(v.size() - 1, size_t(p * v.size()))];
  }
};

Timing time_frames(const std::vector<cv::Mat> &frames,
                   const std::function<int(const cv::Mat &)> &detect) {
  Timing t;
  detect(frames[0]); // warm-up: caches, lazy tables
  for (const cv::Mat &f : frames) {
    const auto t0 = Clock::now();
    t.found += detect(f);
    t.ms.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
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
  int calls = 0;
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
    ++calls;
    return k;
  });
  progress->finish();
  print(label, t, nullptr);
  printf("  per stage (mean ms): coarse %.3f  fine %.3f  graph %.3f  "
         "verify %.3f;  seeds %.0f  segments %.0f  hypotheses %.0f\n",
         sum.coarse_ms / calls, sum.fine_ms / calls, sum.graph_ms / calls,
         sum.verify_ms / calls, double(sum.seeds) / calls,
         double(sum.segments) / calls, double(sum.hypotheses) / calls);
  return t;
}

std::vector<cv::Mat> marker_images(int dict_id) {
  const auto dict = cv::aruco::getPredefinedDictionary(dict_id);
  std::vector<cv::Mat> out;
  for (int i = 0; i < 7; ++i) {
    cv::Mat m;
    cv::aruco::drawMarker(dict, i, 8 * 10, m, 1);
    cv::Mat padded; // white quiet zone of one cell
    cv::copyMakeBorder(m, padded, 10, 10, 10, 10, cv::BORDER_CONSTANT, 255);
    out.push_back(padded);
  }
  return out;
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
        render_view(bench_scene(f, a.photo_dir, nullptr), 0).image);
    s.tags.push_back(
        render_view(bench_scene(f, a.photo_dir, &markers), 0).image);
    s.plain.push_back(render_view(bench_scene(f, "", nullptr), 0).image);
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

int run(int argc, char **argv) {
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return 0;
  cv::setNumThreads(0);
  const FrameSets s = render_frames(a);
  const Detector det(Catalog::thesis_default());
  printf("%d frames 1280x1024 GRAY8, seven targets, single thread\n", a.frames);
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
  }
  if (!a.only_ours)
    time_others(s, t_ours);
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-bench", [&] { return run(argc, argv); });
}
