#include "poscom/stereo/pinhole_calibration.h"

#include "poscom/core/error.h"
#include "poscom/stereo/dlt_calibration.h"

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace poscom {

namespace {

// K of a linear DLT fit (RQ of the 3x3 part), skew dropped.
cv::Mat dlt_intrinsics(const std::vector<Correspondence> &c, int view,
                       const CalibrationOptions &o) {
  Eigen::Vector3d lo = c[0].world_mm, hi = lo;
  for (const auto &p : c) {
    lo = lo.cwiseMin(p.world_mm);
    hi = hi.cwiseMax(p.world_mm);
  }
  const Eigen::Vector3d off = 0.5 * (lo + hi), sc = 0.5 * (hi - lo);
  const double half = 0.5 * std::max(o.image_width, o.image_height);
  const Eigen::Vector2d poff(0.5 * (o.image_width - 1),
                             0.5 * (o.image_height - 1));
  std::vector<Eigen::Vector3d> Xn;
  std::vector<Eigen::Vector2d> fn;
  for (const auto &p : c) {
    Xn.push_back((p.world_mm - off).cwiseQuotient(sc.cwiseMax(1e-6)));
    fn.push_back((p.px[view] - poff) / half);
  }
  DltCamera cam;
  cam.a = solve_linear_dlt(Xn, fn);
  cam.pixel_offset_px = poff;
  cam.pixel_scale_px = {half, half};
  Eigen::Matrix4d W = Eigen::Matrix4d::Identity();
  for (int k = 0; k < 3; ++k) {
    W(k, k) = 1 / std::max(sc[k], 1e-6);
    W(k, 3) = -off[k] / std::max(sc[k], 1e-6);
  }
  Eigen::Matrix<double, 3, 4> P =
      cam.pixel_denormalisation() * dlt_matrix(cam) * W;
  cv::Mat Pcv(3, 4, CV_64F), K, R, t;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k)
      Pcv.at<double>(r, k) = P(r, k);
  cv::decomposeProjectionMatrix(Pcv, K, R, t);
  K /= K.at<double>(2, 2);
  K.at<double>(0, 1) = 0;
  K.at<double>(0, 0) = std::abs(K.at<double>(0, 0));
  K.at<double>(1, 1) = std::abs(K.at<double>(1, 1));
  return K;
}

} // namespace

CameraFunction pinhole_camera_function(int w, int h) {
  return [w, h](const Eigen::VectorXd &th,
                const Eigen::Vector3d &X) -> std::optional<Eigen::Vector2d> {
    PinholeCamera c;
    c.width = w;
    c.height = h;
    c.K << th[0], 0, th[2], 0, th[1], th[3], 0, 0, 1;
    c.D << th[4], th[5], th[6], th[7], th[8];
    const Eigen::Vector3d rv = th.segment<3>(9);
    const Eigen::Matrix3d R =
        rv.norm() > 0 ? Eigen::AngleAxisd(rv.norm(), rv.normalized()).matrix()
                      : Eigen::Matrix3d::Identity();
    return c.project(R * X + th.segment<3>(12));
  };
}

Eigen::VectorXd pack_pinhole_theta(const cv::Mat &K, const cv::Mat &D,
                                   const cv::Mat &R, const cv::Mat &t) {
  Eigen::VectorXd th(15);
  th << K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
      K.at<double>(1, 2), 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0;
  for (int k = 0; k < 5 && k < int(D.total()); ++k)
    th[4 + k] = D.at<double>(k);
  cv::Mat rv;
  cv::Rodrigues(R, rv);
  for (int k = 0; k < 3; ++k) {
    th[9 + k] = rv.at<double>(k);
    th[12 + k] = t.at<double>(k);
  }
  return th;
}

PinholeCamera pinhole_camera_from_cv(const cv::Mat &K, const cv::Mat &D, int w,
                                     int h) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      c.K(r, k) = K.at<double>(r, k);
  for (int k = 0; k < 5; ++k)
    c.D[k] = D.at<double>(k);
  return c;
}

namespace {

// The joint fit's focal lengths within 20 % of one camera's own fit: a real
// refinement moves them by tenths of a per cent.
bool near_single_fit(const cv::Mat &K, const cv::Mat &K_single) {
  for (int k = 0; k < 2; ++k) {
    const double f = K.at<double>(k, k), f0 = K_single.at<double>(k, k);
    if (!(std::isfinite(f) && f > 0.8 * f0 && f < 1.2 * f0))
      return false;
  }
  return true;
}

} // namespace

PinholeCalibration calibrate_pinhole(const std::vector<Correspondence> &c,
                                     const CalibrationOptions &opts,
                                     const std::string &source) {
  validate_correspondences(c, opts, 12, true, source);
  const cv::Size size(opts.image_width, opts.image_height);
  std::vector<std::vector<cv::Point3f>> obj(1);
  std::vector<std::vector<cv::Point2f>> img[2];
  img[0].resize(1);
  img[1].resize(1);
  for (const auto &p : c) {
    obj[0].emplace_back(float(p.world_mm.x()), float(p.world_mm.y()),
                        float(p.world_mm.z()));
    for (int v = 0; v < 2; ++v)
      img[v][0].emplace_back(float(p.px[v].x()), float(p.px[v].y()));
  }
  cv::Mat K[2], D[2];
  try {
    cv::Mat rv1, t1;
    for (int v = 0; v < 2; ++v) {
      K[v] = dlt_intrinsics(c, v, opts);
      D[v] = cv::Mat::zeros(5, 1, CV_64F);
      std::vector<cv::Mat> rv, tv;
      cv::calibrateCamera(obj, img[v], size, K[v], D[v], rv, tv,
                          cv::CALIB_USE_INTRINSIC_GUESS);
      if (v == 0) {
        rv1 = rv[0].clone();
        t1 = tv[0].clone();
      }
    }
    const cv::Mat K_single[2] = {K[0].clone(), K[1].clone()};
    const cv::Mat D_single[2] = {D[0].clone(), D[1].clone()};
    cv::Mat R, T, E, F;
    const cv::TermCriteria until(
        cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
    cv::stereoCalibrate(obj, img[0], img[1], K[0], D[0], K[1], D[1], size, R, T,
                        E, F, cv::CALIB_USE_INTRINSIC_GUESS, until);
    if (!near_single_fit(K[0], K_single[0]) ||
        !near_single_fit(K[1], K_single[1])) {
      // The joint refinement ran away from the single-camera fits (left fx
      // -> -0.01 on 1 of 8 seeded sets of 60 points in the clang build):
      // keep their intrinsics and fit R, T alone.
      for (int v = 0; v < 2; ++v) {
        K[v] = K_single[v].clone();
        D[v] = D_single[v].clone();
      }
      cv::stereoCalibrate(obj, img[0], img[1], K[0], D[0], K[1], D[1], size, R,
                          T, E, F, cv::CALIB_FIX_INTRINSIC, until);
    }
    // The left camera's pose in the world, refined from calibrateCamera's:
    // started from scratch, solvePnP put it behind the points on 1 of 8
    // seeded sets of 60 points (every world pose 3 m off).
    cv::Mat R1;
    cv::solvePnP(obj[0], img[0][0], K[0], D[0], rv1, t1, true,
                 cv::SOLVEPNP_ITERATIVE);
    cv::Rodrigues(rv1, R1);
    PinholeCalibration out;
    PinholeStereo &p = out.params;
    p.left = pinhole_camera_from_cv(K[0], D[0], size.width, size.height);
    p.right = pinhole_camera_from_cv(K[1], D[1], size.width, size.height);
    Eigen::Isometry3d T_left_world = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        p.R(r, k) = R.at<double>(r, k);
        T_left_world.linear()(r, k) = R1.at<double>(r, k);
      }
      p.T[r] = T.at<double>(r);
      T_left_world.translation()[r] = t1.at<double>(r);
    }
    p.world_from_left = T_left_world.inverse();
    // Report on the stereo-consistent model, camera 2 placed through R, T.
    const cv::Mat R2 = R * R1, t2 = R * t1 + T;
    const Eigen::VectorXd th[2] = {pack_pinhole_theta(K[0], D[0], R1, t1),
                                   pack_pinhole_theta(K[1], D[1], R2, t2)};
    CalibrationReport &rep = out.report;
    rep.model = "pinhole";
    rep.points = int(c.size());
    std::vector<Eigen::Vector3d> X;
    for (const auto &q : c)
      X.push_back(q.world_mm);
    rep.volume_min_mm = rep.volume_max_mm = X[0];
    for (const auto &x : X) {
      rep.volume_min_mm = rep.volume_min_mm.cwiseMin(x);
      rep.volume_max_mm = rep.volume_max_mm.cwiseMax(x);
    }
    std::array<CameraFunction, 2> fns;
    std::array<Eigen::VectorXd, 2> ths{th[0], th[1]};
    std::array<Eigen::MatrixXd, 2> cov;
    for (int v = 0; v < 2; ++v) {
      std::vector<Eigen::Vector2d> px;
      for (const auto &q : c)
        px.push_back(q.px[v]);
      fns[v] = pinhole_camera_function(size.width, size.height);
      CameraReport &cr = rep.cameras[v];
      fill_camera_report(fns[v], ths[v], X, px, opts.outlier_sigma, cr);
      cr.staged_rms_px = cr.rms_px;
      cr.param_names = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2",
                        "k3", "rx", "ry", "rz", "tx", "ty", "tz"};
      cov[v] = parameter_covariance(fns[v], ths[v], X, px);
      cr.param_stddev = cov[v].diagonal().cwiseMax(0).cwiseSqrt();
    }
    for (int v = 0; v < 2; ++v)
      if (!std::isfinite(rep.cameras[v].rms_px))
        throw Error(source + ": pinhole calibration: the fitted " +
                    (v == 0 ? "left" : "right") +
                    " camera does not see every point in front of it (the "
                    "fit failed): check the correspondences");
    predict_3d_uncertainty(fns, ths, cov, opts.uncertainty_grid, size.width,
                           size.height, rep);
    PinholeStereoModel check(p, source);
    return out;
  } catch (const cv::Exception &e) {
    throw Error(source + ": pinhole calibration: OpenCV failed (" +
                std::string(e.err) + ")");
  }
}

} // namespace poscom
