#include "poscom/stereo/dlt_calibration.h"

#include "poscom/core/error.h"

#include <Eigen/Dense>
#include <cmath>
#include <memory>

namespace poscom {

std::array<double, 11>
solve_linear_dlt(const std::vector<Eigen::Vector3d> &Xn,
                 const std::vector<Eigen::Vector2d> &fn) {
  // F (a8 x + a9 y + a10 z + 1) = a0 x + a1 y + a2 z + a3, likewise G.
  const long n = long(Xn.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 11);
  Eigen::VectorXd b(2 * n);
  for (long i = 0; i < n; ++i) {
    const Eigen::Vector3d &X = Xn[i];
    for (int r = 0; r < 2; ++r) {
      const double u = fn[i][r];
      A.block<1, 3>(2 * i + r, 4 * r) = X.transpose();
      A(2 * i + r, 4 * r + 3) = 1;
      A.block<1, 3>(2 * i + r, 8) = -u * X.transpose();
      b[2 * i + r] = u;
    }
  }
  const Eigen::VectorXd a = A.colPivHouseholderQr().solve(b);
  std::array<double, 11> out{};
  for (int k = 0; k < 11; ++k)
    out[k] = a[k];
  return out;
}

namespace {

// Least-squares polynomial D with F - f = D(f, g) (thesis step 3).
void fit_lens(DltCamera &c, const std::vector<Eigen::Vector2d> &fn,
              const std::vector<Eigen::Vector2d> &target) {
  const int nt = DltCamera::term_count(c.order);
  Eigen::MatrixXd T(fn.size(), nt);
  Eigen::MatrixXd D(fn.size(), 2);
  for (size_t i = 0; i < fn.size(); ++i) {
    const auto t = DltCamera::terms(c.order, fn[i].x(), fn[i].y());
    for (int k = 0; k < nt; ++k)
      T(long(i), k) = t[k];
    D.row(long(i)) = (target[i] - fn[i]).transpose();
  }
  const Eigen::MatrixXd d = T.colPivHouseholderQr().solve(D);
  for (int k = 0; k < nt; ++k) {
    c.df[k] = d(k, 0);
    c.dg[k] = d(k, 1);
  }
}

// Thesis steps 1-6 for one camera, on normalised data.
void staged_solution(DltCamera &c, const std::vector<Eigen::Vector3d> &Xn,
                     const std::vector<Eigen::Vector2d> &fn, int passes) {
  std::vector<Eigen::Vector2d> FF = fn;
  for (int pass = 0; pass < std::max(1, passes); ++pass) {
    c.a = solve_linear_dlt(Xn, FF);
    std::vector<Eigen::Vector2d> F(fn.size());
    for (size_t i = 0; i < fn.size(); ++i)
      F[i] = c.dlt(Xn[i]).value_or(fn[i]);
    fit_lens(c, fn, F);
    for (size_t i = 0; i < fn.size(); ++i)
      FF[i] = c.correct(fn[i]);
  }
}

// Fold the polynomial's affine part (c + B f) into the DLT: F' = M^-1 (F -
// c), M = I + B, so that D' = M^-1 Q has degree >= 2 terms only.
void fold_affine(DltCamera &c) {
  Eigen::Matrix2d M = Eigen::Matrix2d::Identity();
  M << 1 + c.df[1], c.df[2], c.dg[1], 1 + c.dg[2];
  const Eigen::Vector2d k0(c.df[0], c.dg[0]);
  const Eigen::Matrix2d Mi = M.inverse();
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H.topLeftCorner<2, 2>() = Mi;
  H.topRightCorner<2, 1>() = -Mi * k0;
  c.a = dlt_parameters(H * dlt_matrix(c));
  for (size_t k = 0; k < c.df.size(); ++k) {
    const Eigen::Vector2d q =
        k < 3 ? Eigen::Vector2d::Zero()
              : Eigen::Vector2d(Mi * Eigen::Vector2d(c.df[k], c.dg[k]));
    c.df[k] = q.x();
    c.dg[k] = q.y();
  }
}

// theta = a0..a10, df[3..], dg[3..].
Eigen::VectorXd pack(const DltCamera &c) {
  const int nt = int(c.df.size());
  Eigen::VectorXd th(11 + 2 * (nt - 3));
  for (int k = 0; k < 11; ++k)
    th[k] = c.a[k];
  for (int k = 3; k < nt; ++k) {
    th[11 + k - 3] = c.df[k];
    th[11 + nt - 3 + k - 3] = c.dg[k];
  }
  return th;
}

DltCamera unpack(DltCamera c, const Eigen::VectorXd &th) {
  const int nt = int(c.df.size());
  for (int k = 0; k < 11; ++k)
    c.a[k] = th[k];
  for (int k = 3; k < nt; ++k) {
    c.df[k] = th[11 + k - 3];
    c.dg[k] = th[11 + nt - 3 + k - 3];
  }
  return c;
}

std::vector<std::string> names(int nt) {
  std::vector<std::string> n;
  for (int k = 0; k < 11; ++k)
    n.push_back("a" + std::to_string(k));
  for (const char *p : {"df", "dg"})
    for (int k = 3; k < nt; ++k)
      n.push_back(std::string(p) + std::to_string(k));
  return n;
}

CameraFunction camera_function(const DltStereo &s, const DltCamera &base) {
  // The camera is rebuilt only when theta changes: calls come point by
  // point for one theta. Copies share the cache: single-threaded use only.
  struct Cache {
    Eigen::VectorXd th;
    DltCamera cam;
  };
  auto cache = std::make_shared<Cache>();
  return [s, base,
          cache](const Eigen::VectorXd &th,
                 const Eigen::Vector3d &X) -> std::optional<Eigen::Vector2d> {
    if (cache->th.size() != th.size() || cache->th != th) {
      cache->th = th;
      cache->cam = unpack(base, th);
    }
    const DltCamera &c = cache->cam;
    const auto FG = c.dlt(s.normalise_world(X));
    if (!FG)
      return std::nullopt;
    const auto fg = c.uncorrect(*FG);
    if (!fg)
      return std::nullopt;
    return Eigen::Vector2d(fg->cwiseProduct(c.pixel_scale_px) +
                           c.pixel_offset_px);
  };
}

void normalise_world(DltStereo &s, const std::vector<Correspondence> &c,
                     CalibrationReport &rep) {
  Eigen::Vector3d lo = c[0].world_mm, hi = c[0].world_mm;
  for (const auto &p : c) {
    lo = lo.cwiseMin(p.world_mm);
    hi = hi.cwiseMax(p.world_mm);
  }
  rep.volume_min_mm = lo;
  rep.volume_max_mm = hi;
  s.world_offset_mm = 0.5 * (lo + hi);
  // Half range per axis; a flat axis (all z equal is refused earlier, but
  // one axis may be thin) keeps a usable scale.
  s.world_scale_mm = (0.5 * (hi - lo)).cwiseMax(1e-3 * (hi - lo).maxCoeff());
}

} // namespace

DltCalibration calibrate_dlt(const std::vector<Correspondence> &c,
                             const CalibrationOptions &opts,
                             const std::string &source) {
  validate_correspondences(c, opts, 12, true, source);
  if (opts.lens_order < 1 || opts.lens_order > 7)
    throw Error(source + ": lens_order: must be 1..7");
  DltCalibration out;
  DltStereo &s = out.params;
  CalibrationReport &rep = out.report;
  rep.model = "dlt";
  rep.points = int(c.size());
  s.image_width = opts.image_width;
  s.image_height = opts.image_height;
  s.points = int(c.size());
  normalise_world(s, c, rep);
  std::vector<Eigen::Vector3d> X, Xn;
  for (const auto &p : c) {
    X.push_back(p.world_mm);
    Xn.push_back(s.normalise_world(p.world_mm));
  }
  std::array<CameraFunction, 2> fns;
  std::array<Eigen::VectorXd, 2> th;
  std::array<Eigen::MatrixXd, 2> cov;
  for (int v = 0; v < 2; ++v) {
    DltCamera &cam = s.cam[v];
    cam.set_order(opts.lens_order);
    // Same scale on both axes keeps the polynomial isotropic.
    const double half = 0.5 * std::max(opts.image_width, opts.image_height);
    cam.pixel_offset_px = {0.5 * (opts.image_width - 1),
                           0.5 * (opts.image_height - 1)};
    cam.pixel_scale_px = {half, half};
    std::vector<Eigen::Vector2d> px, fn;
    for (const auto &p : c) {
      px.push_back(p.px[v]);
      fn.push_back(
          (p.px[v] - cam.pixel_offset_px).cwiseQuotient(cam.pixel_scale_px));
    }
    staged_solution(cam, Xn, fn, opts.staged_passes);
    fold_affine(cam);
    fns[v] = camera_function(s, cam);
    th[v] = pack(cam);
    CameraReport &cr = rep.cameras[v];
    fill_camera_report(fns[v], th[v], X, px, opts.outlier_sigma, cr);
    cr.staged_rms_px = cr.rms_px;
    if (opts.refine) {
      LmOptions lm = opts.lm;
      lm.label = "camera " + std::to_string(v + 1);
      if (!levenberg_marquardt(fns[v], th[v], X, px, lm, &cr.lm))
        throw Error(source + ": camera " + std::to_string(v + 1) +
                    ": staged solution does not project every point");
      cam = unpack(cam, th[v]);
    }
    fill_camera_report(fns[v], th[v], X, px, opts.outlier_sigma, cr);
    cr.param_names = names(int(cam.df.size()));
    cov[v] = parameter_covariance(fns[v], th[v], X, px);
    cr.param_stddev = cov[v].diagonal().cwiseMax(0).cwiseSqrt();
    s.rms_px[v] = cr.rms_px;
  }
  predict_3d_uncertainty(fns, th, cov, opts.uncertainty_grid, opts.image_width,
                         opts.image_height, rep);
  DltStereoModel check(s, source); // validates the result
  return out;
}

} // namespace poscom
