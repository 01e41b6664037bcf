// Cell calibration (thesis chapter 3, figure 3.2): the rig's pose in the cell
// from the fixed targets of the world map that are visible, by one rigid fit
// to all their vertices, dropping targets that have moved.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/pose.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/world_map.h"

#include <optional>

namespace poscom {

/// T_world_model from the mapped targets among `poses` (model frame, left
/// view labelling). The half turn of each mapped target is chosen jointly
/// (with one mapped target it cannot be, see
/// LocateStats::world_half_turn_ambiguous). A target whose vertices miss
/// the map by more than `outlier_mm` (RMS) is dropped and the fit repeated.
/// nullopt when no mapped target is visible; fills the world_* stats.
std::optional<Eigen::Isometry3d>
place_rig(const FramePoses &poses, const WorldMap &map, const Catalog &catalog,
          double outlier_mm, LocateStats &stats);

} // namespace poscom
