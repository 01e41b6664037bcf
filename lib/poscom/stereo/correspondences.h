// Calibration correspondences (docs/correspondences.md): a world point (mm) and its pixel
// in camera 1 and camera 2. CSV with header x,y,z,f1,g1,f2,g2 in any order;
// optional columns frame, id, vertex; '#' lines are comments.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace poscom {

struct Correspondence {
  Eigen::Vector3d world_mm = Eigen::Vector3d::Zero();
  /// Pixel (f = column, g = row) in camera 1 (left) and camera 2 (right).
  Eigen::Vector2d px[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  int frame = -1;
  int id = -1;
  int vertex = -1;
};

/// Parse CSV text; errors "<source>: line N: <field>: <problem>".
std::vector<Correspondence>
parse_correspondences_csv(const std::string &text, const std::string &source);
std::vector<Correspondence> load_correspondences_csv(const std::string &path);
std::string correspondences_csv(const std::vector<Correspondence> &c);
void save_correspondences_csv(const std::vector<Correspondence> &c,
                              const std::string &path);

} // namespace poscom
