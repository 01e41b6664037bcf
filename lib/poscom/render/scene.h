// The synthetic cell: cameras, targets on their cards, and the conditions
// they are seen under. The test bench for everything downstream, so its
// geometry must be exact (edges within 0.005 px of where projection puts
// them on a noise-free render).
#pragma once

#include "poscom/core/board.h"
#include "poscom/core/catalog.h"
#include "poscom/core/detection.h"
#include "poscom/core/pinhole.h"
#include "poscom/core/target.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace poscom {

/// One camera of the cell.
struct RenderCamera {
  PinholeCamera intrinsics;
  /// Camera from world: X_cam = T_cam_world * X_world.
  Eigen::Isometry3d T_cam_world = Eigen::Isometry3d::Identity();
};

/// A target printed on a white card, placed in the world.
struct RenderTarget {
  int id = 0;
  /// True brightness ratio stripe / surround (linear).
  double ratio = 0.5;
  TargetGeometry geometry;
  /// Reflectance of the card (surround and gap); stripes are ratio * this.
  /// Light-on-dark: the stripes have this reflectance and the surround and
  /// gap ratio * this (the catalog's ratio stays in (0, 1) either way).
  double card_reflectance = 0.85;
  Polarity polarity = Polarity::kDarkOnLight;
  /// Target frame in the world: X_world = T_world_target * X_target.
  Eigen::Isometry3d T_world_target = Eigen::Isometry3d::Identity();
  /// Optional surface texture (a generated target PNG, linear reflectance
  /// 0..1 after decoding: CV_8U / 255, CV_16U / 65535, or CV_32F as is)
  /// replacing the drawn stripes on the face. Centred on the target origin;
  /// texel (i, j) covers x in [(i - cols/2), (i + 1 - cols/2)] * mm_per_px and
  /// row 0 is at +y (the top of the card seen from +z with x to the right).
  /// Outside the texture the card shows card_reflectance.
  cv::Mat texture;
  /// mm per texel; 0 = stretch the texture's width over the card's width
  /// (stripes + margins).
  double texture_mm_per_px = 0.0;
};

/// A calibration board (poscom/core/board.h) printed black on white with a
/// white margin of one square, placed in the world.
struct RenderBoard {
  BoardSpec spec;
  /// Board frame in the world: X_world = T_world_board * X_board.
  Eigen::Isometry3d T_world_board = Eigen::Isometry3d::Identity();
  double white_reflectance = 0.85;
  double black_reflectance = 0.05;
};

/// A polygon in image pixels of one view that multiplies brightness (shadow)
/// or replaces it (occluder: a paper strip of another reflectance).
struct ImagePolygon {
  int view = 0;
  std::vector<Eigen::Vector2d> vertices_px;
  double factor = 0.5; // shadow: multiplier; occluder: reflectance
};

/// How the scene is lit and how the sensor turns light into numbers.
struct RenderConditions {
  /// Irradiance scale: 1 puts a reflectance-1 surface at full scale.
  double lighting_gain = 1.0;
  /// Linear lighting gradient across the image: gain multiplies
  /// (1 + gradient . (px - centre) / half-diagonal); 0.3 = +-30 %.
  Eigen::Vector2d lighting_gradient = Eigen::Vector2d::Zero();
  std::vector<ImagePolygon> shadows;
  std::vector<ImagePolygon> occluders;
  /// Gaussian defocus blur sigma (px); 0 = none.
  double blur_sigma_px = 0.0;
  /// Camera response: value = black + (white - black) * linear^gamma.
  double gamma = 1.0;
  double black_level = 0.0; // in output DN
  /// Shot noise: electrons per output DN (0 = none); read noise sigma (DN).
  double electrons_per_dn = 0.0;
  double read_noise_dn = 0.0;
  /// 8 or 16 bits per pixel (16-bit uses the full 0..65535 range).
  int bit_depth = 8;
  /// Background: mean reflectance, procedural clutter (edges, rectangles of
  /// random reflectance) and an optional photograph, scaled to the image.
  double background_reflectance = 0.35;
  int clutter_count = 0;
  std::string background_image;
  /// Explicit background polygons (factor = reflectance), drawn over the
  /// clutter and under the targets, e.g. clutter of a target-like ratio.
  std::vector<ImagePolygon> background_polygons;
  /// Samples per pixel edge for textures (n x n per pixel). Card regions and
  /// polygons are integrated exactly, without samples.
  int supersampling = 8;
  uint64_t seed = 1;
};

struct Scene {
  std::vector<RenderCamera> cameras; // 0 = left, 1 = right
  std::vector<RenderTarget> targets;
  /// Drawn with the targets, far to near.
  std::vector<RenderBoard> boards;
  RenderConditions conditions;
};

/// Where a target truly is in one view.
struct TargetTruth {
  int id = 0;
  std::array<Eigen::Vector2d, TargetGeometry::kVertexCount> vertices_px{};
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  /// All 8 vertices inside the image and the target facing the camera.
  bool in_view = false;
  /// The printed face (+z) is toward the camera.
  bool facing = false;
};

/// Counts of one render_view call, to see where the time goes.
struct RenderStats {
  int targets_drawn = 0;
  /// Pixels whose footprint was mapped to a target plane.
  long pixels_visited = 0;
  /// Of those, pixels on a region boundary (polygon clipping needed).
  long pixels_clipped = 0;
  /// Pixels whose footprint crossed a card's horizon (drawn as background).
  long pixels_horizon = 0;
  /// Pixels hidden behind a nearer card.
  long pixels_occluded = 0;
  /// Wall time and CPU time of the process (all threads) for the call; on a
  /// shared machine the CPU time is the repeatable figure.
  double seconds = 0.0;
  double cpu_seconds = 0.0;
};

struct RenderedView {
  cv::Mat image; // CV_8UC1 or CV_16UC1
  /// Linear intensity (CV_32FC1) after lighting, shadows and blur, before
  /// the response, noise and quantisation: irradiance x reflectance, where
  /// 1 is full scale. Noise-free, so tests can measure geometry exactly.
  cv::Mat linear;
  std::vector<TargetTruth> truth;
  RenderStats stats;
};

/// Render one view; the same scene and seed give the same pixels.
/// Throws poscom::Error on a bad view index, camera or condition.
RenderedView render_view(const Scene &scene, int view);

/// Ground truth of one view without rendering pixels.
std::vector<TargetTruth> project_truth(const Scene &scene, int view);

/// The default cell: two 1280x1024 cameras, f about 1500 px, baseline
/// 300 mm converging on a point 1 m away, the seven thesis targets
/// (table 4.3) on cards spread over the common field of view.
Scene make_default_cell();

/// Frame `frame` of a sequence from `base` (usually the default cell): the
/// "effector" target (kEffectorTargetId) moves on a smooth closed path
/// around its base pose (+-40 mm in x, +-25 mm in y, +-30 mm in z, in-plane
/// +-12 deg, tilt +-8 deg; periods 60..90 frames), the others stay put, and
/// the noise seed becomes base seed + frame. Frame 0 equals `base`.
Scene cell_at_frame(const Scene &base, int frame);

/// The same cell seen by another rig: both cameras moved together by a
/// turn of `yaw_deg` about the vertical (world y) axis through `pivot_mm`
/// (the middle of the default cell), then by `shift_mm`. Rigs at a few
/// yaws watch one cell from different sides (docs/fusion.md); the world
/// frame, the targets and the conditions stay.
Scene cell_seen_by_rig(const Scene &cell, double yaw_deg,
                       const Eigen::Vector3d &shift_mm = {0, 0, 0},
                       const Eigen::Vector3d &pivot_mm = {0, 0, 1000});

/// Id of the target cell_at_frame() moves.
constexpr int kEffectorTargetId = 10;

/// Stereo extrinsics as cv::stereoCalibrate gives them: X_right = R X_left
/// + T, from cameras 0 and 1. Throws poscom::Error without two cameras.
Eigen::Isometry3d right_from_left(const Scene &scene);

/// Write the rig's true calibration as OpenCV FileStorage (YAML or JSON by
/// extension) in the pinhole layout of docs/calibration-files.md (model,
/// image_width, image_height, K1, D1, K2, D2, R, T in mm, world_from_left).
/// Throws poscom::Error naming the file when it cannot be written.
void save_calibration(const Scene &scene, const std::string &path);

/// Ground truth JSON: cameras, target ids, poses, 3D vertices and the
/// projected vertices per view.
std::string truth_json(const Scene &scene);
/// The same with a "frame" field, one element of a sequence.
std::string truth_json(const Scene &scene, int frame);

} // namespace poscom
