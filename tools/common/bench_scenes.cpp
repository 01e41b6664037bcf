#include "bench_scenes.h"

#include "poscom/core/catalog.h"
#include "poscom/core/facing_pose.h"
#include "poscom/detect/homography.h"

#include <cmath>
#include <iterator>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace poscom {

namespace {
const char *const kBenchBackgrounds[] = {
    "building.jpg", "home.jpg", "stuff.jpg", "board.jpg", "fruits.jpg"};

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
} // namespace

RenderCamera bench_camera(int width, int height) {
  RenderCamera cam;
  cam.intrinsics.width = width;
  cam.intrinsics.height = height;
  const double f = 1500.0 * width / 1280;
  cam.intrinsics.K << f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0,
      1;
  return cam;
}

Eigen::Isometry3d card_pose(const Eigen::Vector3d &p, double inplane_rad,
                            double tilt_rad, double axis_rad) {
  // Facing the cameras, then tilted about an axis in the image plane.
  Eigen::Isometry3d T = facing_pose(p, inplane_rad * 180 / M_PI);
  const Eigen::Vector3d axis(std::cos(axis_rad), std::sin(axis_rad), 0);
  T.linear() =
      Eigen::AngleAxisd(tilt_rad, axis).toRotationMatrix() * T.linear();
  return T;
}

// photo_dir empty: the renderer's plain background (the cell of the demo).
Scene bench_scene(int frame, const std::string &photo_dir,
                  const std::vector<cv::Mat> *markers, int width, int height) {
  Scene s;
  s.cameras = {bench_camera(width, height)};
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
        photo_dir + "/" +
        kBenchBackgrounds[frame % std::size(kBenchBackgrounds)];
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 2.0;
  s.conditions.seed = 50 + frame;
  return s;
}

std::vector<cv::Mat> marker_images(int dict_id, int count) {
  const auto dict = cv::aruco::getPredefinedDictionary(dict_id);
  std::vector<cv::Mat> out;
  for (int i = 0; i < count; ++i) {
    cv::Mat m;
    cv::aruco::drawMarker(dict, i, 8 * 10, m, 1);
    cv::Mat padded; // white quiet zone of one cell
    cv::copyMakeBorder(m, padded, 10, 10, 10, 10, cv::BORDER_CONSTANT, 255);
    out.push_back(padded);
  }
  return out;
}

VideoPlan video_plan(int frames) {
  VideoPlan p;
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0, 1);
  const double speeds[7] = {28, 24, 20, 16, 12, 26, 6};
  for (int i = 0; i < kVideoCards; ++i) {
    VideoMover m;
    const int slot = i == kEntering ? kLeaving : i;
    m.c0 = {slot < 4 ? 200 + 290 * slot : 350 + 290 * (slot - 4),
            slot < 4 ? 270 : 730};
    m.amp = {30, 100};
    m.omega = speeds[slot] / 100;
    m.phase = i;
    m.z = 1100 + 25 * i;
    m.angle0 = 360 * u(rng);
    m.turn_rate = i % 3 == 0 ? 5 : i % 3 == 1 ? -3 : 1;
    m.tilt_amp = i % 2 ? 35 : 0;
    m.tilt_axis = 360 * u(rng);
    p.movers.push_back(m);
  }
  p.leave_start = frames / 5;
  p.enter_start = p.leave_start + 20;
  return p;
}

// Image position (px) of card i at frame f.
Eigen::Vector2d video_position(const VideoPlan &p, int i, int f) {
  const VideoMover &m = p.movers[i];
  // The leaving card holds still in its slot while it goes; the entering
  // one starts from rest on arrival.
  if (i == kLeaving && f >= p.leave_start)
    return video_position(p, i, p.leave_start - 1) +
           Eigen::Vector2d(0, -15.0 * (f - p.leave_start + 1));
  if (i == kEntering) {
    const double travel = 340; // from x = c0.x + 340 at 12 px per frame
    const int arrive = p.enter_start + static_cast<int>(travel / 12);
    if (f < arrive)
      return m.c0 + Eigen::Vector2d(travel - 12.0 * (f - p.enter_start), 0);
    f -= arrive;
    return m.c0 + Eigen::Vector2d(m.amp.x() * std::sin(m.omega_x * f),
                                  m.amp.y() * std::sin(m.omega * f));
  }
  return m.c0 + Eigen::Vector2d(m.amp.x() * std::sin(m.omega_x * f + m.phase),
                                m.amp.y() * std::sin(m.omega * f + m.phase));
}

Scene video_scene(const VideoPlan &p, int f, const std::string &photo_dir,
                  const std::vector<cv::Mat> *markers) {
  Scene s;
  s.cameras = {bench_camera(1280, 1024)};
  const Catalog cat = Catalog::thesis_default();
  const auto &K = s.cameras[0].intrinsics.K;
  for (int i = 0; i < kVideoCards; ++i) {
    const VideoMover &m = p.movers[i];
    Eigen::Vector2d c = video_position(p, i, f);
    if (i == kEntering && f < p.enter_start)
      c.x() += 1e4; // not there yet
    const int slot = i == kEntering ? kLeaving : i;
    RenderTarget t;
    t.id = cat.entries()[slot].id;
    t.ratio = cat.entries()[slot].ratio;
    const double deg = M_PI / 180;
    t.T_world_target =
        card_pose({(c.x() - K(0, 2)) * m.z / K(0, 0),
                   (c.y() - K(1, 2)) * m.z / K(1, 1), m.z},
                  (m.angle0 + m.turn_rate * f) * deg,
                  m.tilt_amp * std::sin(m.omega * f) * deg, m.tilt_axis * deg);
    if (markers) {
      t.texture = marker_texture((*markers)[i], t.geometry, 0.25);
      t.texture_mm_per_px = 0.25;
    }
    s.targets.push_back(t);
  }
  s.conditions.background_image =
      photo_dir + "/" +
      kBenchBackgrounds[f / 60 % std::size(kBenchBackgrounds)];
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 2.0;
  s.conditions.seed = 5000 + f;
  return s;
}

// The card (stripes and white margin) inside the image: "in view".
bool card_in_view(const TargetTruth &t, const TargetGeometry &g,
                  const cv::Size &size) {
  if (!t.in_view)
    return false;
  const auto model = g.vertices_2d_mm();
  const auto H = fit_homography({model.begin(), model.end()},
                                {t.vertices_px.begin(), t.vertices_px.end()});
  if (!H)
    return false;
  const double hx = g.total_width_mm() / 2 + g.margin_mm,
               hy = g.stripe_length_mm / 2 + g.margin_mm;
  for (const Eigen::Vector2d &c :
       {Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(hx, -hy),
        Eigen::Vector2d(hx, hy), Eigen::Vector2d(-hx, hy)}) {
    const Eigen::Vector2d q = apply_homography(*H, c);
    if (!(q.x() >= 0 && q.y() >= 0 && q.x() <= size.width - 1 &&
          q.y() <= size.height - 1))
      return false;
  }
  return true;
}

} // namespace poscom
