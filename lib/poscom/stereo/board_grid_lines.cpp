#include "poscom/stereo/board_grid_lines.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

/// The band's weight is 1 to 2 px off the line, then falls to 0 over
/// 2 taper_px: a hard cut samples the profile's tail differently at each
/// phase (0.0016 px more error on the renders), and a taper as wide as the
/// blur's tail keeps the far pixels' noise out (blur 1.5 px: 0.0059 px
/// against 0.0080 with a 1 px taper).
constexpr double kFlatPx = 2.0;

/// Pixels within `half` of the line count, with a cosine taper of
/// +-`taper` about it.
struct Band {
  double half = 0, taper = 1;
};

Band band_for_blur(double blur_px) {
  const double taper = std::max(1.0, 2 * blur_px - 0.5);
  return {kFlatPx + taper, taper};
}
/// Variance (px^2) a line's gradient profile has with no blur: the
/// pixel's box (1/12) and the central difference's two-pixel span along x
/// and y, seen across a line of normal n ((nx^4 + ny^4) / 3: 1/3 square to
/// the grid, 1/6 at 45 deg).
double unblurred_variance_px2(const Eigen::Vector2d &n) {
  return 1.0 / 12 + (std::pow(n.x(), 4) + std::pow(n.y(), 4)) / 3;
}
/// The starts are a gradient corner's, within 0.02 px; a crossing further
/// off than this is a fit gone wrong (another edge in the band).
constexpr double kMaxShiftPx = 1.0;

/// One grid line through a corner: direction and the distance to the
/// neighbouring corner on each side (+u, -u).
struct GridLine {
  Eigen::Vector2d u;
  double length[2];
  /// Where the stretch starts at the earliest: past the other line's band
  /// and blur, further on a skewed grid (refine_on_grid_lines).
  double t0_px = 0;
  Eigen::Vector2d normal() const { return {-u.y(), u.x()}; }
};

/// The line's offset along its normal as a function of the position t
/// along it: a + b t + c t^2 (c takes the lens's bend).
struct LineCurve {
  Eigen::Vector3d abc = Eigen::Vector3d::Zero();
  double variance_px2 = 0; ///< of the gradient profile about the curve
  bool ok = false;
};

struct Gradients {
  cv::Mat gx, gy; // central differences, CV_32F
};

Gradients central_differences(const cv::Mat &gray) {
  cv::Mat f;
  gray.convertTo(f, CV_32F);
  Gradients g;
  cv::Sobel(f, g.gx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(f, g.gy, CV_32F, 0, 1, 1, 0.5);
  return g;
}

/// Which corner holds each grid index (-1: none or more than one).
struct GridIndex {
  int cols = 0, rows = 0;
  std::vector<int> corner;
  const cv::Point2f *at(int r, int c,
                        const std::vector<cv::Point2f> &px) const {
    if (r < 0 || c < 0 || r >= rows || c >= cols)
      return nullptr;
    const int k = corner[size_t(r * cols + c)];
    return k < 0 ? nullptr : &px[size_t(k)];
  }
};

/// The two lines of the corner at `q` (grid index `id`) from its grid
/// neighbours; a line with a neighbour on one side only takes that side's
/// vector for both.
bool grid_lines(const GridIndex &grid, int id, const cv::Point2f &q,
                const std::vector<cv::Point2f> &px, double max_length_px,
                GridLine out[2]) {
  const int r = id / grid.cols, c = id % grid.cols;
  for (int l = 0; l < 2; ++l) {
    const int dr = l, dc = 1 - l;
    const cv::Point2f *p = grid.at(r + dr, c + dc, px),
                      *m = grid.at(r - dr, c - dc, px);
    if (!p && !m)
      return false;
    const cv::Point2f vp = p ? *p - q : q - *m, vm = m ? q - *m : vp;
    const Eigen::Vector2d a(vp.x, vp.y), b(vm.x, vm.y);
    if (!(a.norm() > 0 && b.norm() > 0 && a.norm() < max_length_px &&
          b.norm() < max_length_px))
      return false; // also NaN and infinite starts
    out[l].u = (a.normalized() + b.normalized()).normalized();
    out[l].length[0] = a.norm();
    out[l].length[1] = b.norm();
  }
  return true;
}

/// Weighted sums of one half-line's pixels for the regression of their
/// offset on (1, t, t^2), with the gradient's raw sign.
struct HalfLineSums {
  double mass = 0, moment2 = 0;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// The weight of a pixel `off` px from the band's centre line.
double band_weight(double off, const Band &band) {
  if (off <= band.half - band.taper)
    return 1.0;
  return 0.5 * (1 + std::cos(M_PI * (off - band.half + band.taper) /
                             (2 * band.taper)));
}

/// Pixel box of the band about the stretch [t_from, t_to] of a half-line.
cv::Rect band_box(const Eigen::Vector2d &q, const Eigen::Vector2d &dir,
                  double t_from, double t_to, double reach) {
  const Eigen::Vector2d e0 = q + t_from * dir, e1 = q + t_to * dir;
  const int x0 = int(std::floor(std::min(e0.x(), e1.x()) - reach)),
            x1 = int(std::ceil(std::max(e0.x(), e1.x()) + reach)),
            y0 = int(std::floor(std::min(e0.y(), e1.y()) - reach)),
            y1 = int(std::ceil(std::max(e0.y(), e1.y()) + reach));
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

/// Sums over the half-line on `side` (0: +u, 1: -u), from t0 to the
/// neighbour less t0, or less where the band would leave the image (a band
/// cut across the line biases the moment; a shorter stretch does not).
/// False when under 4 px of it are left.
bool half_line_sums(const Gradients &g, const Eigen::Vector2d &q,
                    const GridLine &line, int side,
                    const Eigen::Vector3d &centre, const Band &band,
                    HalfLineSums &out) {
  const Eigen::Vector2d u = line.u, n = line.normal();
  const double reach = band.half + band.taper,
               t0 = std::max({band.half + 2, reach, line.t0_px});
  const double s = side == 0 ? 1 : -1;
  const cv::Rect image(1, 1, g.gx.cols - 2, g.gx.rows - 2);
  double t1 = line.length[side] - t0;
  // The band follows the curve: the box takes its bend too.
  auto box_to = [&](double t) {
    return band_box(q, s * u, t0, t, reach + std::abs(centre(2)) * t * t);
  };
  cv::Rect box = box_to(t1);
  while (t1 - t0 >= 4 && (box & image) != box)
    box = box_to(--t1);
  if (!(t1 - t0 >= 4))
    return false;
  const double mid = 0.5 * (t0 + t1), half = 0.5 * (t1 - t0);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const float *gx = g.gx.ptr<float>(y), *gy = g.gy.ptr<float>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      const Eigen::Vector2d d(x - q.x(), y - q.y());
      const double t = u.dot(d), offset = n.dot(d), along = s * t;
      const double off =
          std::abs(offset - centre(0) - (centre(1) + centre(2) * t) * t);
      if (along < t0 || along > t1 || off >= reach)
        continue;
      const double z = (along - mid) / half;
      const double mass = (gx[x] * n.x() + gy[x] * n.y()) * (1 - z * z) *
                          (1 - z * z) * band_weight(off, band);
      const Eigen::Vector3d phi(1, t, t * t);
      out.mass += mass;
      out.M.noalias() += mass * phi * phi.transpose();
      out.v.noalias() += mass * offset * phi;
      out.moment2 += mass * offset * offset;
    }
  }
  return true;
}

/// Mass-weighted fit of the line's curve: each pixel's mass is its
/// gradient across the line (sign-corrected per side: the squares swap at
/// the corner), tapered along the line so that the stretch's ends do not
/// depend on the phase either. The mass's first moment across the line is
/// the edge's position; the fit is that moment's regression on t. The band
/// is centred on `centre`, the curve as last fitted.
LineCurve fit_curve(const Gradients &g, const Eigen::Vector2d &q,
                    const GridLine &line, const Eigen::Vector3d &centre,
                    const Band &band) {
  HalfLineSums side[2];
  for (int k = 0; k < 2; ++k)
    if (!half_line_sums(g, q, line, k, centre, band, side[k]))
      return {};
  // Across the corner the squares swap, so the edge's polarity flips.
  if (!(side[0].mass * side[1].mass < 0))
    return {};
  const double s0 = side[0].mass > 0 ? 1 : -1, s1 = -s0;
  const Eigen::Matrix3d M = s0 * side[0].M + s1 * side[1].M;
  const Eigen::Vector3d v = s0 * side[0].v + s1 * side[1].v;
  const double moment2 = s0 * side[0].moment2 + s1 * side[1].moment2;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(M);
  if (!(M(0, 0) > 0) || ldlt.info() != Eigen::Success || !ldlt.isPositive())
    return {};
  LineCurve c;
  c.abc = ldlt.solve(v);
  c.variance_px2 = (moment2 - c.abc.dot(v)) / M(0, 0);
  c.ok = c.abc.allFinite();
  return c;
}

/// Where the two curves cross, relative to q (Newton on their offsets).
Eigen::Vector2d crossing(const GridLine line[2], const LineCurve curve[2]) {
  Eigen::Vector2d d(0, 0);
  for (int it = 0; it < 8; ++it) {
    Eigen::Matrix2d A;
    Eigen::Vector2d r;
    for (int l = 0; l < 2; ++l) {
      const Eigen::Vector2d u = line[l].u, n = line[l].normal();
      const Eigen::Vector3d &k = curve[l].abc;
      const double t = u.dot(d);
      A.row(l) = n.transpose() - (k(1) + 2 * k(2) * t) * u.transpose();
      r(l) = k(0) + k(1) * t + k(2) * t * t - n.dot(d);
    }
    const Eigen::Vector2d step = A.partialPivLu().solve(r);
    if (!step.allFinite())
      return Eigen::Vector2d::Constant(1e30);
    d += step;
    if (step.norm() < 1e-9)
      break;
  }
  return d;
}

/// The corner at the crossing of its lines, each line refitted twice about
/// the last crossing, turned to the curve's slope there. False when a line
/// does not fit or the crossing runs off.
bool refine_corner(const Gradients &g, GridLine line[2], const Band &band,
                   Eigen::Vector2d &q) {
  const Eigen::Vector2d start = q;
  LineCurve c[2];
  for (int outer = 0; outer < 3; ++outer) {
    for (int l = 0; l < 2; ++l) {
      c[l] = fit_curve(g, q, line[l], Eigen::Vector3d(0, 0, c[l].abc(2)), band);
      if (!c[l].ok)
        return false;
    }
    const Eigen::Vector2d d = crossing(line, c);
    if (!((q + d - start).norm() <= kMaxShiftPx))
      return false;
    q += d;
    for (int l = 0; l < 2; ++l) {
      const Eigen::Vector3d &k = c[l].abc;
      const double t = line[l].u.dot(d);
      line[l].u =
          (line[l].u + (k(1) + 2 * k(2) * t) * line[l].normal()).normalized();
    }
  }
  return true;
}

/// The edges' blur sigma (px): median over the lines of their gradient
/// profiles' spread less the spread the pixel and the difference give,
/// measured in a band of up to 6 px (2 px of blur) that `room_px` allows.
double measured_blur_px(const Gradients &g, const std::vector<GridLine> &lines,
                        const std::vector<Eigen::Vector2d> &q,
                        const std::vector<double> &room_px) {
  std::vector<double> blur2;
  for (size_t k = 0; k < q.size(); ++k) {
    const Band probe = {std::min(6.0, room_px[k] - 2), 1.0};
    if (probe.half < 3)
      continue;
    for (int l = 0; l < 2; ++l) {
      const GridLine &line = lines[2 * k + l];
      const LineCurve c =
          fit_curve(g, q[k], line, Eigen::Vector3d::Zero(), probe);
      if (c.ok)
        blur2.push_back(c.variance_px2 - unblurred_variance_px2(line.normal()));
    }
  }
  if (blur2.empty())
    return 0;
  std::nth_element(blur2.begin(), blur2.begin() + long(blur2.size() / 2),
                   blur2.end());
  return std::sqrt(std::max(0.0, blur2[blur2.size() / 2]));
}

/// |sin| of the angle between a corner's two lines.
double sin_between(const GridLine line[2]) {
  return std::abs(line[0].u.x() * line[1].u.y() -
                  line[0].u.y() * line[1].u.x());
}

/// How far (px) from each of its lines the corner's squares show only
/// that line's edge: `free_fraction` of the spacing along the other line,
/// times the sine of the angle between them (a skewed grid has less room).
double room_px(const GridLine line[2], double free_fraction) {
  const double sin_angle = sin_between(line);
  const double shortest = std::min({line[0].length[0], line[0].length[1],
                                    line[1].length[0], line[1].length[1]});
  return free_fraction * shortest * sin_angle;
}

} // namespace

GridLineStats refine_on_grid_lines(const cv::Mat &gray, int grid_cols,
                                   int grid_rows, const std::vector<int> &ids,
                                   std::vector<cv::Point2f> &px,
                                   const GridLineOptions &o) {
  GridLineStats st;
  st.kept = int(px.size());
  if (px.empty() || px.size() != ids.size() || grid_cols < 1 || grid_rows < 1 ||
      int64_t(grid_cols) * grid_rows > 1000000)
    return st;
  // A neighbour further than the image's diagonal is no neighbour (and
  // bounds the stretches' lengths).
  const double max_length_px = std::hypot(gray.cols, gray.rows);
  GridIndex grid{grid_cols, grid_rows,
                 std::vector<int>(size_t(grid_cols * grid_rows), -1)};
  for (size_t k = 0; k < ids.size(); ++k)
    if (ids[k] >= 0 && ids[k] < grid_cols * grid_rows) {
      int &c = grid.corner[size_t(ids[k])];
      c = c == -1 ? int(k) : -2; // a duplicate leaves the index unknown
    }
  for (int &c : grid.corner)
    c = std::max(c, -1);

  // Lines of every corner from the starts, before any corner moves.
  std::vector<GridLine> lines(2 * px.size());
  std::vector<size_t> with_lines;
  std::vector<Eigen::Vector2d> q;
  std::vector<double> room;
  for (size_t k = 0; k < px.size(); ++k)
    if (ids[k] >= 0 && ids[k] < grid_cols * grid_rows &&
        grid.corner[size_t(ids[k])] == int(k) &&
        grid_lines(grid, ids[k], px[k], px, max_length_px,
                   &lines[2 * with_lines.size()])) {
      with_lines.push_back(k);
      q.emplace_back(px[k].x, px[k].y);
      room.push_back(
          room_px(&lines[2 * (with_lines.size() - 1)], o.free_fraction));
    }
  const Gradients g = central_differences(gray);
  st.blur_px = measured_blur_px(g, lines, q, room);
  Band band = band_for_blur(st.blur_px);
  if (o.band_px > 0) {
    const double half = std::max(3.0, o.band_px);
    band = {half, half - kFlatPx};
  }
  st.band_px = band.half;
  st.taper_px = band.taper;
  st.kept = int(px.size());
  for (size_t i = 0; i < with_lines.size(); ++i) {
    // The band, its taper and the blur's reach must stay off the print's
    // other edges (ChArUco: the markers).
    if (band.half + band.taper + 2 * st.blur_px + 1 > room[i])
      continue;
    // The other line's band and blur cross this one's within reach cot(a)
    // of the corner, a the angle between the lines.
    GridLine *line = &lines[2 * i];
    const double sin_a = sin_between(line),
                 cos_a = std::abs(line[0].u.dot(line[1].u));
    line[0].t0_px = line[1].t0_px =
        (band.half + band.taper) * cos_a / std::max(sin_a, 0.1) +
        2 * st.blur_px + 1;
    Eigen::Vector2d c = q[i];
    if (refine_corner(g, line, band, c)) {
      px[with_lines[i]] = {float(c.x()), float(c.y())};
      ++st.refined;
      --st.kept;
    }
  }
  return st;
}

} // namespace poscom
