// Calibration data collection (thesis 5.2): join the per-frame detections
// of a stereo sequence with measured target positions into calibration
// correspondences.
//
// Detections: JSON lines of docs/json-lines.md ("Detections"), either one file with
// "view": "left"|"right" per line, or a left and a right file.
// Measured positions, per frame and target id, one of:
//  - JSON: objects {"frame": N, "targets": [ {"id": I, ...} ]}, one per
//    line or as a {"frames": [...]} document (the renderer's truth.json
//    loads as is). Each target gives its 8 world vertices ("vertices_mm"
//    or "vertices_world_mm", contract order) or its pose ("T_world_target"
//    4x4, or "position_mm" + "rotation" 9 numbers row-major, as a pose
//    line); a pose is turned into vertices with the catalog geometry.
//  - CSV with header frame,id,vertex,x,y,z: measured corners (CMM style),
//    vertex = contract index 0..7 (P1..P4 = 0, 5, 6, 3).
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/detection.h"
#include "poscom/stereo/correspondences.h"

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace poscom {

/// frame -> detections of view 0 (left) and 1 (right).
using DetectionSequence = std::map<int64_t, std::array<ViewDetections, 2>>;
/// frame -> id -> measured world vertices (a vertex may be missing).
using MeasuredSequence =
    std::map<int64_t, std::map<int, std::array<std::optional<Eigen::Vector3d>,
                                               TargetGeometry::kVertexCount>>>;

/// Add detection lines; `view` 0/1 forces the view, -1 reads "view".
void read_detection_lines(const std::string &text, const std::string &source,
                          int view, DetectionSequence &seq);
/// Measured positions (JSON or CSV, told apart by the first character).
MeasuredSequence read_measured_positions(const std::string &text,
                                         const std::string &source,
                                         const Catalog &catalog);

struct CollectOptions {
  /// 4: the external corners P1..P4, as the thesis did; 8: all vertices.
  int vertices = 4;
  /// Resolve the half turn between the detector's labelling and the
  /// measured one per target and view, by the consistency of a linear DLT
  /// fitted to all of them (needs most targets labelled alike, which the
  /// detector's rule gives for targets of similar orientation).
  bool resolve_half_turn = true;
};

struct CollectStats {
  int frames = 0;
  int targets_used = 0;
  int skipped_missing_view = 0;
  int skipped_not_measured = 0;
  int skipped_duplicate_id = 0;
  int skipped_missing_vertex = 0;
  int half_turns[2] = {0, 0};
};

std::vector<Correspondence> collect_correspondences(
    const DetectionSequence &det, const MeasuredSequence &measured,
    const CollectOptions &opts = {}, CollectStats *stats = nullptr);

} // namespace poscom
