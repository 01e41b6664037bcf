// Fixed targets of the cell and their poses in the cell frame (thesis
// figure 3.2): the world map the Locator uses to place the rig.
//
// File layout (JSON):
//   { "poscom_world_map": 1, "frame": "cell",
//     "targets": [ { "id": 4, "position_mm": [x, y, z],
//                    "rotation": [9 numbers, row-major, target -> cell] },
//                  { "id": 6, "vertices_mm": [[x,y,z] x 8] }, ... ] }
// A target is given either by its pose (position_mm + rotation) or by its 8
// measured vertices (e.g. from a CMM, contract order); when vertices are
// given they are used as measured and the pose is fitted to them.
#pragma once

#include "poscom/core/target.h"

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace poscom {

struct MappedTarget {
  int id = -1;
  /// T_world_target.
  Eigen::Isometry3d T_world_target = Eigen::Isometry3d::Identity();
  /// The 8 vertices in the world frame (measured, or the model placed by
  /// T_world_target), contract order.
  std::array<Eigen::Vector3d, TargetGeometry::kVertexCount> vertices_mm{};
  /// True when the file gave measured vertices; false when they are the
  /// model placed by the pose (the Locator then re-places the catalog's
  /// geometry of this id).
  bool vertices_measured = false;
};

struct WorldMap {
  /// Name of the cell frame, written as the pose reference ("world" unless
  /// the file names it).
  std::string frame = "world";
  std::vector<MappedTarget> targets;

  const MappedTarget *find(int id) const;
  bool empty() const { return targets.empty(); }
};

/// Parse world-map JSON; `geometry_for_id` sizes targets given by pose (the
/// catalog's geometry; default geometry when the id is unknown).
WorldMap parse_world_map_json(const std::string &text,
                              const std::string &source,
                              const TargetGeometry &geometry = {});
/// Load a world-map file; errors name the file and field.
WorldMap load_world_map(const std::string &path,
                        const TargetGeometry &geometry = {});
std::string world_map_to_json(const WorldMap &map);

} // namespace poscom
