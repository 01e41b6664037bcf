// Target geometry and target frame (docs/target.md).
//
// Target frame: origin at the target centre, x across the stripes (stripe 0 at
// x < 0, stripe 1 at x > 0), y along the stripes, z = x cross y, out of the
// printed face toward the viewer. Millimetres.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace poscom {

/// Optional mark that breaks the half-turn symmetry (docs/target.md, "Mark";
/// beyond the thesis): a square of full-contrast ink (black on a light card,
/// white on a dark one) in the card margin. Its half-turn image (-x, -y)
/// stays plain surround, so the detector can tell the two labellings apart.
struct TargetMark {
  /// Centre in the target frame (mm).
  double x_mm = 0.0, y_mm = 0.0;
  /// Side of the square (mm); 0 = no mark.
  double size_mm = 0.0;

  bool present() const { return size_mm > 0; }
};

/// The two-stripe flat target of thesis 4.1 (figure 4.1).
struct TargetGeometry {
  /// Stripe width w (mm); the thesis used one inch.
  double stripe_width_mm = 25.4;
  /// Stripe length L (mm); twice the width in the thesis.
  double stripe_length_mm = 50.8;
  /// Gap g between the stripes (mm).
  double gap_mm = 25.4;
  /// White margin around the stripes on the printed card (mm). Not part of
  /// the contract geometry; the detector needs bright surround to measure the
  /// brightness ratio, so a card narrower than this is a bad target.
  double margin_mm = 25.4;
  /// Symmetry mark; none on the thesis's targets.
  TargetMark mark;

  /// Number of vertices of the target graph.
  static constexpr int kVertexCount = 8;

  /// The 8 stripe vertices in contract order: each stripe counter-clockwise
  /// seen from +z, starting at its min-x, min-y corner (z = 0).
  std::array<Eigen::Vector3d, kVertexCount> vertices_mm() const;

  /// The same in the plane (x, y) of the target.
  std::array<Eigen::Vector2d, kVertexCount> vertices_2d_mm() const;

  /// Indices of the 4 external corners P1..P4 (v0, v5, v6, v3).
  static constexpr std::array<int, 4> kExternalCorners = {0, 5, 6, 3};

  /// Vertex permutation of the half turn about z: vertex i maps onto
  /// kHalfTurn[i] (v0<->v6, v1<->v7, v2<->v4, v3<->v5).
  static constexpr std::array<int, kVertexCount> kHalfTurn = {6, 7, 4, 5,
                                                              2, 3, 0, 1};

  /// Full width across both stripes: 2w + g (mm).
  double total_width_mm() const { return 2 * stripe_width_mm + gap_mm; }

  /// Whether the sizes are positive and finite.
  bool valid() const;

  /// The recommended mark: in the margin's corner beyond stripe 0's +y end,
  /// at (-(g/2 + w + margin/4), L/2 + 3 margin/4), side 0.3 min(w, margin).
  /// Beyond the ends of every stripe edge (a mark beside an edge, within
  /// the fine search's reach under tilt, moved its vertices: RMS +5 %), clear
  /// of the verification's bright samples.
  TargetMark default_mark() const;

  /// Why `mark` does not fit the card ("" when it does or there is none):
  /// it must lie in the margin clear of the stripes and the card's edge by
  /// 0.1 of its side, and must not overlap its own half-turn image.
  std::string mark_problem() const;
};

/// Region of a target-frame point (x, y), used to verify a hypothesis and to
/// render: a stripe, the gap between them, the surround, or off the card.
enum class TargetRegion { kStripe, kGap, kSurround, kOffCard };

/// Classify a target-frame point (mm) against the geometry.
TargetRegion classify_target_point(const TargetGeometry &g, double x_mm,
                                   double y_mm);

} // namespace poscom
