// The scenes poscom-bench renders: seven targets (or, for AprilTag and
// aruco, seven of their markers at the same size) on photographs or on the
// demo cell's plain background, still or as a moving video sequence.
#pragma once

#include "poscom/render/scene.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace poscom {

/// The bench's camera: 1500 px focal length at 1280 px wide, scaled with
/// the width (the targets fill the same part of the view), centred.
RenderCamera bench_camera(int width, int height);

/// A card at p (mm, camera frame) facing the camera, turned in-plane, then
/// tilted about an in-plane axis (rad).
Eigen::Isometry3d card_pose(const Eigen::Vector3d &p, double inplane_rad,
                            double tilt_rad, double axis_rad);

/// The markers 0..count-1 of an aruco dictionary, with a one-cell white
/// quiet zone.
std::vector<cv::Mat> marker_images(int dict_id, int count = 7);

/// Still frame `frame`: seven targets at seeded poses, on a photograph from
/// photo_dir (empty: the plain background); with `markers`, each card shows
/// its marker instead of the stripes.
Scene bench_scene(int frame, const std::string &photo_dir,
                  const std::vector<cv::Mat> *markers, int width = 1280,
                  int height = 1024);

// --video: a rendered sequence. Seven targets on a 4-3 grid move up and
// down by up to 100 px and sideways by 30 px (peak speeds 6-28 px per
// frame), turn by up to 5 deg per frame, and every other one tilts by up to
// 35 deg: the cards never overlap. The top-right one leaves through the top
// edge from 20 % of the sequence (15 px per frame) and another card with
// its id enters from the right edge 20 frames later (12 px per frame) into
// its place. The photograph behind changes every 60 frames.
struct VideoMover {
  Eigen::Vector2d c0, amp;
  double omega = 0, omega_x = 0.21, phase = 0, z = 1100;
  double angle0 = 0, turn_rate = 0, tilt_amp = 0, tilt_axis = 0;
};

constexpr int kVideoCards = 8; // seven in view at a time
constexpr int kLeaving = 3, kEntering = 7;

struct VideoPlan {
  std::vector<VideoMover> movers;
  int leave_start = 0, enter_start = 0;
};

VideoPlan video_plan(int frames);

/// Image position (px) of card i at frame f.
Eigen::Vector2d video_position(const VideoPlan &p, int i, int f);

/// Frame f of the sequence (1280x1024), with markers as bench_scene.
Scene video_scene(const VideoPlan &p, int f, const std::string &photo_dir,
                  const std::vector<cv::Mat> *markers);

/// The card (stripes and white margin) of a truth target inside the image:
/// what "fully in view" means for a find rate.
bool card_in_view(const TargetTruth &t, const TargetGeometry &g,
                  const cv::Size &size);

} // namespace poscom
