// The conditions of real light and real lenses the detector must survive,
// one seeded scene generator per class: shadow strips across the cards,
// large close targets through the thesis's own camera, low contrast with
// noise, strong lens distortion with no intrinsics given, steep tilt,
// dim light with gradients, and the range of stripe widths. Shared by
// bench_recall (the figures) and test_recall (what must hold).
#pragma once

#include "detect_scenes.h"

#include <functional>
#include <string>

namespace poscom::test {

/// One frame of a class: the scene (camera 0 is the one detected) and the
/// detector options a user would give for it.
struct RecallFrame {
  Scene scene;
  DetectorOptions options;
};

struct RecallClass {
  std::string name;
  std::string description;
  std::function<RecallFrame(std::mt19937_64 &rng)> make;
};

inline double uniform(std::mt19937_64 &rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// Plain sensor: noise 1 DN, blur 0.6 px, random gain in [lo, hi].
inline void plain_sensor(Scene &s, std::mt19937_64 &rng, double gain_lo = 0.8,
                         double gain_hi = 1.0) {
  s.conditions.read_noise_dn = 1.0;
  s.conditions.blur_sigma_px = 0.6;
  s.conditions.lighting_gain = uniform(rng, gain_lo, gain_hi);
  s.conditions.seed = rng();
}

/// Seven targets 900-1300 mm away, tilted up to `tilt_deg`, on a plain
/// sensor with gain in [gain_lo, gain_hi].
inline RecallFrame seven_frame(const PinholeCamera &cam, std::mt19937_64 &rng,
                               double tilt_deg, double gain_lo = 0.8,
                               double gain_hi = 1.0) {
  RecallFrame f;
  f.scene = random_seven(cam, rng, tilt_deg, 900, 1300);
  plain_sensor(f.scene, rng, gain_lo, gain_hi);
  return f;
}

/// A strip of half the light, `width_px` wide, through `centre` at `angle`,
/// long enough to cross the whole card.
inline ImagePolygon shadow_band(const Eigen::Vector2d &centre, double angle,
                                double width_px, double length_px) {
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), n(-u.y(), u.x());
  ImagePolygon p;
  p.factor = 0.5;
  const double h = width_px / 2, l = length_px / 2;
  p.vertices_px = {centre - l * u - h * n, centre + l * u - h * n,
                   centre + l * u + h * n, centre - l * u + h * n};
  return p;
}

/// Pixels per mm on the card at its centre (from the projected stripe).
inline double px_per_mm(const TargetTruth &t, const TargetGeometry &g) {
  const auto &v = t.vertices_px;
  const double len = 0.5 * ((v[3] - v[0]).norm() + (v[2] - v[1]).norm());
  return len / g.stripe_length_mm;
}

/// Shadows of thin objects: strips 10-24 mm wide at half the light, at
/// any angle across random cards (sometimes two over one card, sometimes
/// one along the gap), tilt to 60 deg, gain 0.3-0.95. One to three
/// shadowing events a frame, an event one strip or two over one card (up
/// to six strips, three over one card when events meet), or with
/// `strips_in_all` one to three strips a frame in all, as issue 14 states
/// the condition.
inline RecallFrame shadows_frame(std::mt19937_64 &rng,
                                 bool strips_in_all = false) {
  RecallFrame f = seven_frame(test_camera(false), rng, 60, 0.3, 0.95);
  const auto truth = project_truth(f.scene, 0);
  const int strips = 1 + static_cast<int>(rng() % 3);
  const TargetGeometry g;
  for (int k = 0, placed = 0; strips_in_all ? placed < strips : k < strips;
       ++k) {
    const TargetTruth &t = truth[rng() % truth.size()];
    const double ppm = px_per_mm(t, g);
    const auto &v = t.vertices_px;
    const double width = uniform(rng, 10, 24) * ppm;
    const double length = 4 * g.total_width_mm() * ppm;
    const int kind = static_cast<int>(rng() % 4);
    if (kind == 0) { // along the gap
      const Eigen::Vector2d a = 0.5 * (v[1] + v[4]), b = 0.5 * (v[2] + v[7]);
      const Eigen::Vector2d d = b - a;
      f.scene.conditions.shadows.push_back(shadow_band(
          0.5 * (a + b), std::atan2(d.y(), d.x()) + uniform(rng, -0.05, 0.05),
          width, length));
      ++placed;
    } else { // across, at any angle, through a random point of the target
      const int strips_here =
          kind == 1 && !(strips_in_all && strips - placed < 2) ? 2 : 1;
      placed += strips_here;
      for (int j = 0; j < strips_here; ++j) {
        const Eigen::Vector2d c =
            t.center_px +
            Eigen::Vector2d(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5)) *
                g.total_width_mm() * ppm;
        f.scene.conditions.shadows.push_back(
            shadow_band(c, uniform(rng, 0, M_PI), width, length));
      }
    }
  }
  return f;
}

/// The thesis's camera (768x494, f 16 mm, fx 1920 / fy 1646, k1 -0.2)
/// with one target 550-700 mm away, yawed up to 17 deg: stripes 80-110 px
/// wide, 130-170 px long, edges curved; no intrinsics given.
inline PinholeCamera thesis_close_camera() {
  PinholeCamera c;
  c.width = 768;
  c.height = 494;
  c.K << 1920, 0, 383.6, 0, 1646, 246.8, 0, 0, 1;
  c.D << -0.2, 0, 0, 0, 0;
  return c;
}

inline RecallFrame close_frame(std::mt19937_64 &rng) {
  RecallFrame f;
  f.scene = one_camera_scene(thesis_close_camera());
  const Catalog cat = Catalog::thesis_default();
  const auto &e = cat.entries()[rng() % cat.size()];
  const double z = uniform(rng, 550, 700);
  const Eigen::Vector3d pos(uniform(rng, -0.06, 0.06) * z,
                            uniform(rng, -0.04, 0.04) * z, z);
  Eigen::Isometry3d T = card_pose(pos, uniform(rng, -20, 20), 0, 0);
  T.linear() = Eigen::AngleAxisd(deg2rad(uniform(rng, -17, 17)),
                                 Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(deg2rad(uniform(rng, -8, 8)),
                                 Eigen::Vector3d::UnitX()) *
               T.linear();
  f.scene.targets.push_back(make_target(e, T));
  plain_sensor(f.scene, rng);
  return f;
}

/// A camera in video mode (gamma 0.45, given to the detector) with read
/// noise 3 DN: the palest ids have the least contrast.
inline RecallFrame low_contrast_frame(std::mt19937_64 &rng) {
  RecallFrame f = seven_frame(test_camera(false), rng, 40);
  f.scene.conditions.gamma = 0.45;
  f.scene.conditions.read_noise_dn = 3.0;
  f.options.response.gamma = 0.45;
  return f;
}

/// Radial distortion k1 in +-0.25 (and k2 a little), no intrinsics given:
/// edges curve by several pixels over a target near the corners.
inline RecallFrame distorted_frame(std::mt19937_64 &rng) {
  PinholeCamera cam = test_camera(false);
  cam.D << uniform(rng, -0.25, 0.25), uniform(rng, -0.05, 0.05), 0, 0, 0;
  return seven_frame(cam, rng, 40);
}

/// The same with the principal point up to 40 px off the image centre: the
/// detector's own radial term (radial_term.h) assumes the frame's centre.
inline RecallFrame off_centre_frame(std::mt19937_64 &rng) {
  PinholeCamera cam = test_camera(false);
  cam.D << uniform(rng, -0.25, 0.25), uniform(rng, -0.05, 0.05), 0, 0, 0;
  cam.K(0, 2) += uniform(rng, -40, 40);
  cam.K(1, 2) += uniform(rng, -40, 40);
  return seven_frame(cam, rng, 40);
}

inline RecallFrame tilt_frame(std::mt19937_64 &rng) {
  return seven_frame(test_camera(false), rng, 60);
}

/// Gain 0.3-1 with a lighting gradient up to +-30 % across the image.
inline RecallFrame gain_frame(std::mt19937_64 &rng) {
  RecallFrame f = seven_frame(test_camera(false), rng, 40, 0.3, 1.0);
  const double a = uniform(rng, 0, 2 * M_PI), m = uniform(rng, 0, 0.3);
  f.scene.conditions.lighting_gradient =
      m * Eigen::Vector2d(std::cos(a), std::sin(a));
  return f;
}

/// One target whose stripes are 8 px up to 256 px wide (log-uniform): at
/// the top, a stripe 40 % of the image width long and the target 60 % of
/// it across, the largest whose surround still shows on both sides.
inline RecallFrame stripe_width_frame(std::mt19937_64 &rng) {
  RecallFrame f;
  PinholeCamera cam = test_camera(false);
  f.scene = one_camera_scene(cam);
  const Catalog cat = Catalog::thesis_default();
  const auto &e = cat.entries()[rng() % cat.size()];
  // Tilt foreshortens the stripe by at most cos(tilt): the nominal width
  // makes up for it, so the narrowest stripe seen is still 8 px wide.
  const double w_px = std::exp(uniform(rng, std::log(8.0), std::log(256.0)));
  const double tilt = uniform(rng, 0, 30);
  const double z =
      cam.K(0, 0) * e.geometry.stripe_width_mm * std::cos(deg2rad(tilt)) / w_px;
  // Keep the target (3 stripe widths across) and some surround in view.
  const double room =
      std::max(0.0, 0.5 * cam.height - 1.8 * w_px) / cam.K(0, 0);
  const Eigen::Vector3d pos(uniform(rng, -room, room) * z,
                            uniform(rng, -0.5, 0.5) * room * z, z);
  f.scene.targets.push_back(make_target(
      e, card_pose(pos, uniform(rng, 0, 360), tilt, uniform(rng, 0, 360))));
  plain_sensor(f.scene, rng);
  return f;
}

/// The plain conditions the detector already meets (the control class).
inline RecallFrame plain_frame(std::mt19937_64 &rng) {
  return seven_frame(test_camera(false), rng, 40);
}

inline std::vector<RecallClass> recall_classes() {
  return {
      {"plain", "tilt to 40 deg, gain 0.8-1, noise 1 DN", plain_frame},
      {"shadows",
       "1-3 events of 1-2 half-light strips 10-24 mm, tilt to 60, gain "
       "0.3-0.95",
       [](std::mt19937_64 &rng) { return shadows_frame(rng); }},
      {"shadows-3", "the same with 1-3 strips a frame in all (issue 14)",
       [](std::mt19937_64 &rng) { return shadows_frame(rng, true); }},
      {"close", "thesis camera 768x494, k1 -0.2, 550-700 mm, yaw 17 deg",
       close_frame},
      {"low-contrast", "gamma 0.45 given, read noise 3 DN", low_contrast_frame},
      {"distorted", "k1 -0.25..0.25, no intrinsics given", distorted_frame},
      {"off-centre", "the same, principal point up to 40 px off centre",
       off_centre_frame},
      {"tilt", "tilt to 60 deg", tilt_frame},
      {"gain", "gain 0.3-1, gradient to +-30 %", gain_frame},
      {"stripe-width", "stripes 8-256 px wide (40 % of the width long)",
       stripe_width_frame},
  };
}

/// Found, wrong and vertex error of a set of targets (a class, one id).
struct RecallTally {
  int total = 0, found = 0, wrong = 0;
  double ss = 0;      // squared vertex error, px^2
  double outward = 0; // signed error away from the stripe centre, px
  int vertices = 0;
  /// Counts one target in view against its match.
  void add(const TargetTruth &t, const TruthMatch &m) {
    ++total;
    if (!m.found)
      return;
    if (m.id != t.id) {
      ++wrong;
      return;
    }
    ++found;
    const auto &v = t.vertices_px;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector2d c = i < 4 ? 0.25 * (v[0] + v[1] + v[2] + v[3])
                                      : 0.25 * (v[4] + v[5] + v[6] + v[7]);
      ss += m.error_px[i].squaredNorm();
      outward += m.error_px[i].dot((v[i] - c).normalized());
      ++vertices;
    }
  }
  double recall() const { return total ? double(found) / total : 0; }
  double rms() const { return vertices ? std::sqrt(ss / vertices) : 0; }
  double bias() const { return vertices ? outward / vertices : 0; }
};

/// The class of that name; an empty one (no generator) when none has it.
inline RecallClass recall_class(const std::string &name) {
  for (const auto &c : recall_classes())
    if (c.name == name)
      return c;
  return {};
}

} // namespace poscom::test
