// What the detector reports for one image: docs/json-lines.md,
// "Detections". Pixel coordinates are OpenCV's: (0,0) is the
// centre of the top-left pixel, x right, y down.
#pragma once

#include "poscom/core/target.h"

#include <Eigen/Core>
#include <array>
#include <vector>

namespace poscom {

/// The symmetry mark (TargetGeometry::mark) of one detection.
enum class MarkState {
  kNone,   ///< the catalog entry has no mark (or the target is unnamed)
  kFound,  ///< the mark was seen: the labelling is the target's own
  kHidden, ///< a marked target whose mark was not told: the labelling rule
};

/// "none", "found", "hidden" (the JSON lines' "mark").
inline const char *to_string(MarkState m) {
  return m == MarkState::kFound    ? "found"
         : m == MarkState::kHidden ? "hidden"
                                   : "none";
}

/// One target found in one image.
struct TargetDetection {
  int id = -1;
  /// Brightness ratio measured over all edge points of the target.
  double ratio = 0.0;
  /// The 8 vertices in the order of docs/target.md, pixels.
  std::array<Eigen::Vector2d, TargetGeometry::kVertexCount> vertices_px{};
  /// Image of the target centre P0 (through the homography, not the mean).
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  /// Confidence in [0, 1]: how well the hypothesis fits the target model.
  double score = 0.0;
  /// RMS distance of the vertices from the model homography (px).
  double homography_rms_px = 0.0;
  /// Edge points that support the target's lines.
  int edge_points = 0;
  /// kFound: the vertices are labelled so that the mark lies at its model
  /// position (a unique pose); otherwise the detector's half-turn rule.
  MarkState mark = MarkState::kNone;
};

/// Everything found in one image.
struct ViewDetections {
  int image_width = 0;
  int image_height = 0;
  std::vector<TargetDetection> targets;
  /// Targets whose geometry and photometry fit the model but whose ratio
  /// names no catalog entry under the camera response the evidence
  /// supports (id -1, `ratio` as measured): never guessed, never located.
  std::vector<TargetDetection> unidentified;
  /// Targets whose white card is saturated: found by their shape, never
  /// named (a clipped card gives no ratio). Lower the exposure or gain.
  std::vector<TargetDetection> saturated;
};

} // namespace poscom
