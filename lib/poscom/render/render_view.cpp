#include "poscom/core/error.h"
#include "poscom/render/background.h"
#include "poscom/render/board_raster.h"
#include "poscom/render/image_polygon_paint.h"
#include "poscom/render/scene.h"
#include "poscom/render/sensor.h"
#include "poscom/render/target_raster.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <numeric>

namespace poscom {

namespace {

const RenderCamera &camera_of(const Scene &scene, int view) {
  if (view < 0 || view >= int(scene.cameras.size()))
    throw Error("scene: cameras[" + std::to_string(view) + "]: no such view (" +
                std::to_string(scene.cameras.size()) + " cameras)");
  const RenderCamera &cam = scene.cameras[view];
  if (cam.intrinsics.width <= 0 || cam.intrinsics.height <= 0)
    throw Error("scene: cameras[" + std::to_string(view) +
                "]: image size must be positive");
  if (!(cam.intrinsics.K(0, 0) > 0 && cam.intrinsics.K(1, 1) > 0) ||
      !cam.intrinsics.K.allFinite() || !cam.intrinsics.D.allFinite())
    throw Error("scene: cameras[" + std::to_string(view) +
                "]: K must have positive focal lengths, K and D finite");
  return cam;
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

} // namespace

std::vector<TargetTruth> project_truth(const Scene &scene, int view) {
  const RenderCamera &cam = camera_of(scene, view);
  const PinholeCamera &pin = cam.intrinsics;
  // Vertices this close to the border are not "in view": a detector cannot
  // measure an edge it sees only a few pixels of.
  const double margin_px = 3;
  std::vector<TargetTruth> out;
  for (const RenderTarget &t : scene.targets) {
    TargetTruth truth;
    truth.id = t.id;
    const Eigen::Isometry3d T_cam_target = cam.T_cam_world * t.T_world_target;
    truth.facing = T_cam_target.inverse().translation().z() > 0;
    const auto verts = t.geometry.vertices_mm();
    bool inside = true;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int i = 0; i < TargetGeometry::kVertexCount; ++i) {
      const auto px = pin.project(T_cam_target * verts[i]);
      truth.vertices_px[i] = px ? *px : Eigen::Vector2d(nan, nan);
      inside = inside && px && px->x() >= margin_px - 0.5 &&
               px->y() >= margin_px - 0.5 &&
               px->x() <= pin.width - 0.5 - margin_px &&
               px->y() <= pin.height - 0.5 - margin_px;
    }
    const auto c = pin.project(T_cam_target.translation());
    truth.center_px = c ? *c : Eigen::Vector2d(nan, nan);
    truth.in_view = inside && truth.facing;
    out.push_back(truth);
  }
  return out;
}

RenderedView render_view(const Scene &scene, int view) {
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = process_cpu_seconds();
  const RenderCamera &cam = camera_of(scene, view);
  const RenderConditions &c = scene.conditions;
  validate_conditions(c);
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  RenderedView out;
  // Scratch images kept per thread: fresh 5 MB buffers cost page faults
  // that, on a busy machine, take longer than drawing into them.
  thread_local cv::Mat refl, depth;
  background_reflectance(c, view, w, h, refl);
  depth.create(h, w, CV_32F);
  depth.setTo(std::numeric_limits<float>::infinity());
  // Far to near, so a nearer card's edge pixels blend over the farther one;
  // boards are numbered after the targets.
  const size_t nt = scene.targets.size();
  std::vector<size_t> order(nt + scene.boards.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> z(order.size());
  for (size_t i = 0; i < order.size(); ++i)
    z[i] = i < nt ? target_depth_mm(scene.targets[i], cam)
                  : board_depth_mm(scene.boards[i - nt], cam);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return z[a] > z[b]; });
  for (size_t i : order)
    if (i < nt)
      rasterize_target(scene.targets[i], cam, c.supersampling, refl, depth,
                       out.stats);
    else
      rasterize_board(scene.boards[i - nt], cam, refl, depth, out.stats);
  for (const auto &o : c.occluders)
    if (o.view == view)
      paint_polygon(refl, o.vertices_px, o.factor, PaintMode::kReplace);
  out.linear = expose(refl, c, view);
  out.image = sensor_output(out.linear, c, view);
  out.truth = project_truth(scene, view);
  out.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  out.stats.cpu_seconds = process_cpu_seconds() - cpu_start;
  return out;
}

} // namespace poscom
