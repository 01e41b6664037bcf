#include "poscom/render/background.h"

#include "poscom/core/error.h"
#include "poscom/render/image_polygon_paint.h"

#include <cmath>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace poscom {

namespace {

cv::Mat load_photo_reflectance(const std::string &path, int width, int height) {
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
  if (img.empty())
    throw Error(path + ": background_image: cannot read as an image");
  cv::Mat f;
  img.convertTo(f, CV_32F, img.depth() == CV_16U ? 1.0 / 65535 : 1.0 / 255);
  cv::Mat out;
  cv::resize(f, out, cv::Size(width, height), 0, 0,
             f.cols > width ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

/// The last photograph loaded, so a sequence of renders reads it once.
const cv::Mat &photo_reflectance(const std::string &path, int width,
                                 int height) {
  static std::mutex mutex;
  static std::string cached_path;
  static std::filesystem::file_time_type cached_time;
  static cv::Mat cached;
  std::error_code ec;
  const auto time = std::filesystem::last_write_time(path, ec);
  std::lock_guard<std::mutex> lock(mutex);
  if (ec || cached_path != path || cached_time != time ||
      cached.cols != width || cached.rows != height) {
    cached = load_photo_reflectance(path, width, height);
    cached_path = path;
    cached_time = time;
  }
  return cached;
}

} // namespace

std::vector<ImagePolygon> make_clutter(int count, int view, int width,
                                       int height, uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 7919 * (view + 1));
  std::uniform_real_distribution<double> u(0, 1);
  const double diag = std::hypot(width, height);
  // Edges (half the image each) first, so the smaller shapes stay visible.
  std::vector<ImagePolygon> edges, shapes;
  for (int k = 0; k < count; ++k) {
    ImagePolygon p;
    p.view = view;
    p.factor = 0.05 + 0.9 * u(rng);
    // One draw per statement: the order in which function arguments are
    // evaluated is unspecified (gcc and clang differ), and a seed must give
    // the same clutter with both. This is the order gcc used.
    const double cy = u(rng) * height, cx = u(rng) * width;
    const Eigen::Vector2d c(cx, cy);
    const double angle = u(rng) * M_PI;
    const double kind = u(rng);
    if (kind < 0.5) { // rectangle
      const double across = 15 + 185 * u(rng), along = 15 + 185 * u(rng);
      p.vertices_px = rotated_rectangle(c, along, across, angle);
      shapes.push_back(std::move(p));
    } else if (kind < 0.85) { // stripe
      const double across = 3 + 37 * u(rng), along = 100 + 500 * u(rng);
      p.vertices_px = rotated_rectangle(c, along, across, angle);
      shapes.push_back(std::move(p));
    } else { // edge: one side of a huge square passes through c
      const Eigen::Vector2d n(std::cos(angle), std::sin(angle));
      p.vertices_px =
          rotated_rectangle(c + n * diag, 2 * diag, 2 * diag, angle);
      edges.push_back(std::move(p));
    }
  }
  edges.insert(edges.end(), shapes.begin(), shapes.end());
  return edges;
}

void background_reflectance(const RenderConditions &c, int view, int width,
                            int height, cv::Mat &refl) {
  if (!(c.background_reflectance >= 0 && c.background_reflectance <= 1))
    throw Error("conditions: background_reflectance: must be in [0, 1]");
  if (c.clutter_count < 0)
    throw Error("conditions: clutter_count: must be >= 0");
  refl.create(height, width, CV_32F); // reuses the caller's buffer
  if (c.background_image.empty())
    refl.setTo(c.background_reflectance);
  else
    photo_reflectance(c.background_image, width, height).copyTo(refl);
  for (const auto &p :
       make_clutter(c.clutter_count, view, width, height, c.seed))
    paint_polygon(refl, p.vertices_px, p.factor, PaintMode::kReplace);
  for (const auto &p : c.background_polygons)
    if (p.view == view)
      paint_polygon(refl, p.vertices_px, p.factor, PaintMode::kReplace);
}

} // namespace poscom
