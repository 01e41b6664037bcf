#include "poscom/stereo/board_grid_lines.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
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

/// Band used to measure the blur: wide enough for 2 px of blur.
constexpr Band kBlurProbe = {6.0, 1.0};

Band band_for_blur(double blur_px) {
  const double taper = std::max(1.0, 2 * blur_px - 0.5);
  return {kFlatPx + taper, taper};
}
/// Variance (px^2) a line's gradient profile has with no blur: the pixel's
/// box (1/12) and the central difference's two-pixel span (1/3).
constexpr double kUnblurredVariancePx2 = 1.0 / 12 + 1.0 / 3;
constexpr double kMaxShiftPx = 1.0;

/// One grid line through a corner: direction and the distance to the
/// neighbouring corner on each side (+u, -u).
struct GridLine {
  Eigen::Vector2d u;
  double length[2];
};

/// The line's offset along its normal n = (-u.y, u.x) as a function of the
/// position t along it: a + b t + c t^2 (c takes the lens's bend).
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

/// Corner k's two lines from its neighbours in the grid; a line with a
/// neighbour on one side only takes that side's vector for both.
bool grid_lines(const std::vector<int> &where, int cols, int rows, int id,
                const std::vector<cv::Point2f> &px, GridLine out[2]) {
  const int r = id / cols, c = id % cols;
  auto at = [&](int rr, int cc) -> const cv::Point2f * {
    if (rr < 0 || cc < 0 || rr >= rows || cc >= cols)
      return nullptr;
    const int k = where[size_t(rr * cols + cc)];
    return k < 0 ? nullptr : &px[size_t(k)];
  };
  const cv::Point2f &q = px[size_t(where[size_t(id)])];
  for (int l = 0; l < 2; ++l) {
    const int dr = l, dc = 1 - l;
    const cv::Point2f *p = at(r + dr, c + dc), *m = at(r - dr, c - dc);
    if (!p && !m)
      return false;
    const cv::Point2f vp = p ? *p - q : q - *m, vm = m ? q - *m : vp;
    const Eigen::Vector2d a(vp.x, vp.y), b(vm.x, vm.y);
    if (!(a.norm() > 0 && b.norm() > 0))
      return false;
    out[l].u = (a.normalized() + b.normalized()).normalized();
    out[l].length[0] = a.norm();
    out[l].length[1] = b.norm();
  }
  return true;
}

/// Mass-weighted fit of the line's curve: each pixel's mass is its
/// gradient across the line (sign-corrected per side: the squares swap at
/// the corner), tapered along the line so that the stretch's ends do not
/// depend on the phase either. The mass's first moment across the line is
/// the edge's position; the fit is that moment's regression on t.
LineCurve fit_curve(const Gradients &g, const Eigen::Vector2d &q,
                    const GridLine &line, const Eigen::Vector3d &centre,
                    const Band &band) {
  const Eigen::Vector2d u = line.u, n(-u.y(), u.x());
  const double reach = band.half + band.taper,
               t0 = std::max(band.half + 2, reach);
  double side_mass[2] = {0, 0};
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  double S = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int side = 0; side < 2; ++side) {
      const double L = line.length[side], s = side == 0 ? 1 : -1;
      const double mid = 0.5 * L, half = 0.5 * L - t0;
      if (!(half > 1))
        return {};
      const Eigen::Vector2d e0 = q + s * t0 * u, e1 = q + s * (L - t0) * u;
      const double x0 = std::min(e0.x(), e1.x()) - reach,
                   x1 = std::max(e0.x(), e1.x()) + reach,
                   y0 = std::min(e0.y(), e1.y()) - reach,
                   y1 = std::max(e0.y(), e1.y()) + reach;
      const int ix0 = std::max(1, int(std::ceil(x0))),
                ix1 = std::min(g.gx.cols - 2, int(std::floor(x1))),
                iy0 = std::max(1, int(std::ceil(y0))),
                iy1 = std::min(g.gx.rows - 2, int(std::floor(y1)));
      for (int y = iy0; y <= iy1; ++y) {
        const float *gx = g.gx.ptr<float>(y), *gy = g.gy.ptr<float>(y);
        for (int x = ix0; x <= ix1; ++x) {
          const Eigen::Vector2d d(x - q.x(), y - q.y());
          const double t = u.dot(d), del = n.dot(d), at = s * t;
          const double ad =
              std::abs(del - centre(0) - (centre(1) + centre(2) * t) * t);
          if (at < t0 || at > L - t0 || ad >= reach)
            continue;
          const double z = (at - mid) / half, w_t = (1 - z * z) * (1 - z * z);
          const double w_n =
              ad <= band.half - band.taper
                  ? 1.0
                  : 0.5 * (1 + std::cos(M_PI * (ad - band.half + band.taper) /
                                        (2 * band.taper)));
          const double m = (gx[x] * n.x() + gy[x] * n.y()) * w_t * w_n;
          if (pass == 0) {
            side_mass[side] += m;
            continue;
          }
          const double mm = side_mass[side] > 0 ? m : -m;
          const Eigen::Vector3d phi(1, t, t * t);
          M.noalias() += mm * phi * phi.transpose();
          v.noalias() += mm * del * phi;
          S += mm * del * del;
        }
      }
    }
  // Across the corner the squares swap, so the edge's polarity flips.
  if (!(side_mass[0] * side_mass[1] < 0) || !(M(0, 0) > 0))
    return {};
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(M);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
    return {};
  LineCurve c;
  c.abc = ldlt.solve(v);
  c.variance_px2 = (S - c.abc.dot(v)) / M(0, 0);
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
      const Eigen::Vector2d u = line[l].u, n(-u.y(), u.x());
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
/// the last crossing and direction. nullopt-like false when a line does not
/// fit or the crossing runs off.
bool refine_corner(const Gradients &g, GridLine line[2], const Band &band,
                   Eigen::Vector2d &q) {
  const Eigen::Vector2d start = q;
  LineCurve c[2];
  for (int outer = 0; outer < 3; ++outer) {
    for (int l = 0; l < 2; ++l)
      if (!(c[l] = fit_curve(g, q, line[l], Eigen::Vector3d(0, 0, c[l].abc(2)),
                             band))
               .ok)
        return false;
    const Eigen::Vector2d d = crossing(line, c);
    if (!((q + d - start).norm() <= kMaxShiftPx))
      return false;
    q += d;
    for (int l = 0; l < 2; ++l) {
      const Eigen::Vector2d u = line[l].u, n(-u.y(), u.x());
      line[l].u = (u + c[l].abc(1) * n).normalized();
    }
  }
  return true;
}

/// The edges' blur sigma (px): median over the lines of their gradient
/// profiles' spread, less the spread the pixel and the difference give.
double measured_blur_px(const Gradients &g, const std::vector<GridLine> &lines,
                        const std::vector<Eigen::Vector2d> &q) {
  std::vector<double> var;
  for (size_t k = 0; k < q.size(); ++k)
    for (int l = 0; l < 2; ++l) {
      const LineCurve c = fit_curve(g, q[k], lines[2 * k + l],
                                    Eigen::Vector3d::Zero(), kBlurProbe);
      if (c.ok && c.variance_px2 > 0)
        var.push_back(c.variance_px2);
    }
  if (var.empty())
    return 0;
  std::nth_element(var.begin(), var.begin() + long(var.size() / 2), var.end());
  return std::sqrt(std::max(0.0, var[var.size() / 2] - kUnblurredVariancePx2));
}

} // namespace

GridLineStats refine_on_grid_lines(const cv::Mat &gray, int grid_cols,
                                   const std::vector<int> &ids,
                                   std::vector<cv::Point2f> &px,
                                   const GridLineOptions &o) {
  GridLineStats st;
  if (px.empty() || px.size() != ids.size() || grid_cols < 1)
    return st;
  const int max_id = *std::max_element(ids.begin(), ids.end());
  const int rows = max_id / grid_cols + 1;
  std::vector<int> where(size_t(rows * grid_cols), -1);
  for (size_t k = 0; k < ids.size(); ++k)
    if (ids[k] >= 0)
      where[size_t(ids[k])] = int(k);

  // Lines of every corner from the starts, before any corner moves.
  std::vector<GridLine> lines(2 * px.size());
  std::vector<char> has_lines(px.size(), 0);
  std::vector<Eigen::Vector2d> q(px.size());
  std::vector<Eigen::Vector2d> probe_q;
  std::vector<GridLine> probe_lines;
  double spacing = 1e30;
  for (size_t k = 0; k < px.size(); ++k) {
    q[k] = {px[k].x, px[k].y};
    if (ids[k] < 0 ||
        !grid_lines(where, grid_cols, rows, ids[k], px, &lines[2 * k]))
      continue;
    has_lines[k] = 1;
    probe_q.push_back(q[k]);
    for (int l = 0; l < 2; ++l) {
      probe_lines.push_back(lines[2 * k + l]);
      spacing = std::min(
          {spacing, lines[2 * k + l].length[0], lines[2 * k + l].length[1]});
    }
  }
  const Gradients g = central_differences(gray);
  st.blur_px = measured_blur_px(g, probe_lines, probe_q);
  Band band = band_for_blur(st.blur_px);
  if (o.band_px > 0)
    band = {o.band_px, std::max(1.0, o.band_px - kFlatPx)};
  st.band_px = band.half;
  st.taper_px = band.taper;
  // The band, its taper and the blur's reach must stay off the print's
  // other edges (ChArUco: the markers).
  const bool fits =
      has_lines.end() != std::find(has_lines.begin(), has_lines.end(), 1) &&
      band.half + band.taper + 2 * st.blur_px + 1 <= o.free_fraction * spacing;
  for (size_t k = 0; k < px.size(); ++k) {
    Eigen::Vector2d c = q[k];
    if (fits && has_lines[k] && refine_corner(g, &lines[2 * k], band, c)) {
      px[k] = {float(c.x()), float(c.y())};
      ++st.refined;
    } else {
      ++st.kept;
    }
  }
  return st;
}

} // namespace poscom
