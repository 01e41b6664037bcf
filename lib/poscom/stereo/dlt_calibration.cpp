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

// Least-squares Brown lens with measured - corrected = brown(F) - F; linear
// in k1 k2 p1 p2 k3 at the DLT's corrected points F.
void fit_brown(DltCamera &c, const std::vector<Eigen::Vector2d> &fn,
               const std::vector<Eigen::Vector2d> &F) {
  Eigen::MatrixXd A(2 * F.size(), 5);
  Eigen::VectorXd b(2 * F.size());
  for (size_t i = 0; i < F.size(); ++i) {
    const double x = F[i].x(), y = F[i].y(), r2 = x * x + y * y;
    const long r = 2 * long(i);
    A.row(r) << x * r2, x * r2 * r2, 2 * x * y, r2 + 2 * x * x,
        x * r2 * r2 * r2;
    A.row(r + 1) << y * r2, y * r2 * r2, r2 + 2 * y * y, 2 * x * y,
        y * r2 * r2 * r2;
    b.segment<2>(r) = fn[i] - F[i];
  }
  const Eigen::VectorXd k = A.colPivHouseholderQr().solve(b);
  for (int j = 0; j < 5; ++j)
    c.k[j] = k[j];
}

// Principal point and focal lengths of a DLT (world mm -> pixel P):
// K K^T = M M^T with M the left 3x3 scaled to a unit third row.
void principal_point(const Eigen::Matrix<double, 3, 4> &P, Eigen::Vector2d &c,
                     Eigen::Vector2d &f) {
  const Eigen::Matrix3d M = P.leftCols<3>() / P.block<1, 3>(2, 0).norm();
  const Eigen::Vector3d m1 = M.row(0), m2 = M.row(1), m3 = M.row(2);
  c = {m1.dot(m3), m2.dot(m3)};
  const double fy =
      std::sqrt(std::max(m2.squaredNorm() - c.y() * c.y(), 1e-12));
  const double skew = (m1.dot(m2) - c.x() * c.y()) / fy;
  const double fx = std::sqrt(
      std::max(m1.squaredNorm() - c.x() * c.x() - skew * skew, 1e-12));
  f = {fx, fy};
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
    if (c.lens == DltLens::kBrown)
      fit_brown(c, fn, F);
    else
      fit_lens(c, fn, F);
    for (size_t i = 0; i < fn.size(); ++i) {
      FF[i] = c.correct(fn[i]);
      if (!FF[i].allFinite())
        FF[i] = fn[i];
    }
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

// theta = a0..a10, then df[3..], dg[3..] (polynomial) or k1 k2 p1 p2 k3.
Eigen::VectorXd pack(const DltCamera &c) {
  if (c.lens == DltLens::kBrown) {
    Eigen::VectorXd th(16);
    for (int k = 0; k < 11; ++k)
      th[k] = c.a[k];
    for (int k = 0; k < 5; ++k)
      th[11 + k] = c.k[k];
    return th;
  }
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
  if (c.lens == DltLens::kBrown) {
    for (int k = 0; k < 5; ++k)
      c.k[k] = th[11 + k];
    return c;
  }
  for (int k = 3; k < nt; ++k) {
    c.df[k] = th[11 + k - 3];
    c.dg[k] = th[11 + nt - 3 + k - 3];
  }
  return c;
}

std::vector<std::string> names(const DltCamera &c) {
  const int nt = int(c.df.size());
  std::vector<std::string> n;
  for (int k = 0; k < 11; ++k)
    n.push_back("a" + std::to_string(k));
  if (c.lens == DltLens::kBrown) {
    for (const char *p : {"k1", "k2", "p1", "p2", "k3"})
      n.push_back(p);
    return n;
  }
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
    if (opts.dlt_lens == DltLens::kBrown) {
      // The lens about the principal point, in units of the focal lengths,
      // as the pinhole model has it: the normalisation from a first linear
      // DLT (on the default cell its principal point is 0.5 / 1.8 px off
      // the lens centre; such an offset is first order in p1 p2, which
      // absorb it: 0.0003 px rms left on noise-free corners).
      cam.lens = DltLens::kBrown;
      cam.a = solve_linear_dlt(Xn, fn);
      Eigen::Vector2d centre, focal;
      principal_point(cam.pixel_denormalisation() * dlt_matrix(cam) *
                          s.world_normalisation(),
                      centre, focal);
      cam.pixel_offset_px = centre;
      cam.pixel_scale_px = focal;
      for (size_t i = 0; i < fn.size(); ++i)
        fn[i] = (px[i] - centre).cwiseQuotient(focal);
      staged_solution(cam, Xn, fn, opts.staged_passes);
    } else {
      staged_solution(cam, Xn, fn, opts.staged_passes);
      fold_affine(cam);
    }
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
    cr.param_names = names(cam);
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
