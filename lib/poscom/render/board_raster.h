// Draws a calibration board (chessboard or ChArUco) with the same exact box
// filter as the target cards: each pixel's footprint is mapped to the board
// plane and the covered fraction of every black square and marker cell is
// measured by polygon clipping, so corners sit where projection puts them.
#pragma once

#include "poscom/render/scene.h"

#include <opencv2/core.hpp>

namespace poscom {

/// Composite `board` as seen by `camera` over `reflectance` (CV_32FC1);
/// `depth` as for rasterize_target(). Seen from behind, the board is plain
/// white card.
void rasterize_board(const RenderBoard &board, const RenderCamera &camera,
                     cv::Mat &reflectance, cv::Mat &depth, RenderStats &stats);

/// Camera-z (mm) of the board centre, for ordering far to near.
double board_depth_mm(const RenderBoard &board, const RenderCamera &camera);

/// True pixel of every board corner (board_corners_mm() order) in one view;
/// NaN where it does not project.
std::vector<Eigen::Vector2d> board_corners_px(const RenderBoard &board,
                                              const RenderCamera &camera);

/// Board poses (T_left_board, mm) as a user would be told to hold the board
/// before the default cell's rig: centres on a 4 x 3 grid over the common
/// view at 850 and 1150 mm, each tilted by 25..40 deg about an axis that
/// turns by the golden angle from pose to pose (every tilt direction once
/// in a few poses), turned in plane by up to 10 deg; `seed` jitters the
/// centres by +-20 mm.
std::vector<Eigen::Isometry3d>
board_calibration_poses(const BoardSpec &spec, int n, unsigned seed = 1);

} // namespace poscom
