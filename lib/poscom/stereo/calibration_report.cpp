#include "poscom/stereo/calibration_report.h"

#include "poscom/core/error.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

namespace poscom {

void validate_correspondences(const std::vector<Correspondence> &c,
                              const CalibrationOptions &opts, int min_points,
                              bool need_3d, const std::string &source) {
  if (opts.image_width <= 0 || opts.image_height <= 0)
    throw Error(source + ": image size: not given (need width and height)");
  if (int(c.size()) < min_points)
    throw Error(source + ": points: " + std::to_string(c.size()) +
                " correspondences, need at least " +
                std::to_string(min_points));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < c.size(); ++i) {
    const std::string where = source + ": point " + std::to_string(i);
    if (!c[i].world_mm.allFinite() || !c[i].px[0].allFinite() ||
        !c[i].px[1].allFinite())
      throw Error(where + ": not finite");
    for (int v = 0; v < 2; ++v) {
      const auto &p = c[i].px[v];
      if (p.x() < -0.5 || p.y() < -0.5 || p.x() > opts.image_width - 0.5 ||
          p.y() > opts.image_height - 0.5)
        throw Error(where + ": f" + std::to_string(v + 1) + ",g" +
                    std::to_string(v + 1) + ": outside the " +
                    std::to_string(opts.image_width) + "x" +
                    std::to_string(opts.image_height) +
                    " image (mismatched image size?)");
    }
    mean += c[i].world_mm;
  }
  mean /= double(c.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto &p : c)
    S += (p.world_mm - mean) * (p.world_mm - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S / double(c.size()));
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0).cwiseSqrt();
  if (need_3d && !(ev[0] > 1e-3 * ev[2]))
    throw Error(source + ": points: world points are coplanar (spread " +
                std::to_string(ev[0]) +
                " mm across the plane); the DLT "
                "needs points spread in depth");
}

void fill_camera_report(const CameraFunction &fn, const Eigen::VectorXd &theta,
                        const std::vector<Eigen::Vector3d> &X,
                        const std::vector<Eigen::Vector2d> &px,
                        double outlier_sigma, CameraReport &rep) {
  rep.params = theta;
  rep.residuals_px.clear();
  rep.outliers.clear();
  double ss = 0;
  rep.worst_px = 0;
  for (size_t i = 0; i < X.size(); ++i) {
    const auto p = fn(theta, X[i]);
    const Eigen::Vector2d r =
        p ? Eigen::Vector2d(*p - px[i]) : Eigen::Vector2d(INFINITY, INFINITY);
    rep.residuals_px.push_back(r);
    ss += r.squaredNorm();
    if (r.norm() > rep.worst_px) {
      rep.worst_px = r.norm();
      rep.worst_index = int(i);
    }
  }
  rep.rms_px = std::sqrt(ss / double(std::max<size_t>(1, X.size())));
  rep.rms_coord_px = rep.rms_px / std::sqrt(2.0);
  for (size_t i = 0; i < X.size(); ++i)
    if (rep.residuals_px[i].norm() > outlier_sigma * rep.rms_px)
      rep.outliers.push_back(int(i));
}

namespace {

// Jacobian 2x3 of the projection in X (central differences).
bool jac_x(const CameraFunction &fn, const Eigen::VectorXd &th,
           const Eigen::Vector3d &X, Eigen::Matrix<double, 2, 3> &J) {
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d a = X, b = X;
    a[k] += 1e-3;
    b[k] -= 1e-3;
    const auto pa = fn(th, a), pb = fn(th, b);
    if (!pa || !pb)
      return false;
    J.col(k) = (*pa - *pb) / 2e-3;
  }
  return true;
}

} // namespace

void predict_3d_uncertainty(const std::array<CameraFunction, 2> &fn,
                            const std::array<Eigen::VectorXd, 2> &theta,
                            const std::array<Eigen::MatrixXd, 2> &cov, int grid,
                            int w, int h, CalibrationReport &rep) {
  double ss = 0, worst = 0;
  int n = 0;
  std::vector<double> sigmas;
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j)
      for (int k = 0; k < grid; ++k) {
        const Eigen::Vector3d t(i, j, k);
        const Eigen::Vector3d X =
            rep.volume_min_mm + (rep.volume_max_mm - rep.volume_min_mm)
                                    .cwiseProduct(t / std::max(1, grid - 1));
        Eigen::Matrix<double, 4, 3> JX;
        Eigen::Matrix4d Cp = Eigen::Matrix4d::Zero();
        bool ok = true;
        for (int v = 0; v < 2 && ok; ++v) {
          const auto p = fn[v](theta[v], X);
          ok = p && p->x() >= 0 && p->y() >= 0 && p->x() <= w - 1 &&
               p->y() <= h - 1;
          if (!ok)
            break;
          Eigen::Matrix<double, 2, 3> Jx;
          ok = jac_x(fn[v], theta[v], X, Jx);
          JX.block<2, 3>(2 * v, 0) = Jx;
          Eigen::MatrixXd Jt(2, theta[v].size());
          for (long q = 0; q < theta[v].size() && ok; ++q) {
            const double h = 1e-6 * std::max(1e-2, std::abs(theta[v][q]));
            Eigen::VectorXd a = theta[v], b = theta[v];
            a[q] += h;
            b[q] -= h;
            const auto pa = fn[v](a, X), pb = fn[v](b, X);
            ok = pa && pb;
            if (ok)
              Jt.col(q) = (*pa - *pb) / (2 * h);
          }
          if (ok)
            Cp.block<2, 2>(2 * v, 2 * v) = Jt * cov[v] * Jt.transpose();
        }
        if (!ok)
          continue;
        // A pixel shift dp moves the triangulated point by G dp.
        const Eigen::Matrix<double, 3, 4> G =
            (JX.transpose() * JX).inverse() * JX.transpose();
        const double s = std::sqrt((G * Cp * G.transpose()).trace());
        ss += s * s;
        sigmas.push_back(s);
        worst = std::max(worst, s);
        ++n;
      }
  rep.predicted_rms_mm = n ? std::sqrt(ss / n) : 0;
  if (!sigmas.empty()) {
    const auto mid = sigmas.begin() + long(sigmas.size() / 2);
    std::nth_element(sigmas.begin(), mid, sigmas.end());
    rep.predicted_median_mm = *mid;
  }
  rep.predicted_worst_mm = worst;
}

std::string format_report(const CalibrationReport &rep) {
  std::ostringstream o;
  char b[256];
  std::snprintf(b, sizeof b,
                "model %s, %d points, volume [%.1f %.1f %.1f] - "
                "[%.1f %.1f %.1f] mm\n",
                rep.model.c_str(), rep.points, rep.volume_min_mm.x(),
                rep.volume_min_mm.y(), rep.volume_min_mm.z(),
                rep.volume_max_mm.x(), rep.volume_max_mm.y(),
                rep.volume_max_mm.z());
  o << b;
  for (int v = 0; v < 2; ++v) {
    const CameraReport &c = rep.cameras[v];
    std::snprintf(
        b, sizeof b,
        "camera %d: rms %.4f px (%.4f px per coordinate), worst %.4f px (point "
        "%d), staged rms %.4f px, %d LM iterations, %zu outliers "
        "(> 3 sigma)",
        v + 1, c.rms_px, c.rms_coord_px, c.worst_px, c.worst_index,
        c.staged_rms_px, c.lm.iterations, c.outliers.size());
    o << b;
    for (int i : c.outliers)
      o << " " << i;
    o << "\n  parameter stddev:";
    for (long k = 0; k < c.param_stddev.size(); ++k) {
      std::snprintf(b, sizeof b, " %s=%.3g(+-%.2g)",
                    k < long(c.param_names.size()) ? c.param_names[k].c_str()
                                                   : "?",
                    c.params[k], c.param_stddev[k]);
      o << b;
    }
    o << "\n";
  }
  std::snprintf(
      b, sizeof b,
      "predicted 3D uncertainty from the parameter "
      "covariance: median %.4f mm, rms %.4f mm, worst %.4f mm over the volume "
      "seen by both\n",
      rep.predicted_median_mm, rep.predicted_rms_mm, rep.predicted_worst_mm);
  o << b;
  return o.str();
}

cv::Mat plot_residuals(const CalibrationReport &rep,
                       const std::vector<Correspondence> &c, int w, int h,
                       double scale) {
  double worst = 1e-9;
  for (const auto &cam : rep.cameras)
    worst = std::max(worst, cam.worst_px);
  if (!(scale > 0)) // longest arrow about 1/10 of the image width
    scale = 0.1 * w / worst;
  cv::Mat img(h + 60, 2 * w + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int v = 0; v < 2; ++v) {
    const cv::Point off(v * (w + 20), 0);
    cv::rectangle(img, off, off + cv::Point(w - 1, h - 1),
                  cv::Scalar(80, 80, 80));
    cv::putText(img, "camera " + std::to_string(v + 1), off + cv::Point(8, 24),
                cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 1);
    const auto &res = rep.cameras[v].residuals_px;
    for (size_t i = 0; i < c.size() && i < res.size(); ++i) {
      if (!res[i].allFinite())
        continue;
      const cv::Point2d p(c[i].px[v].x(), c[i].px[v].y());
      const cv::Point2d q = p + cv::Point2d(res[i].x(), res[i].y()) * scale;
      const bool out = std::find(rep.cameras[v].outliers.begin(),
                                 rep.cameras[v].outliers.end(),
                                 int(i)) != rep.cameras[v].outliers.end();
      cv::circle(img, off + cv::Point(p), 2, cv::Scalar(120, 120, 120), -1);
      cv::arrowedLine(img, off + cv::Point(p), off + cv::Point(q),
                      out ? cv::Scalar(0, 0, 255) : cv::Scalar(200, 60, 0), 1,
                      cv::LINE_AA, 0, 0.2);
    }
  }
  // Scale bar: the length of a 10^k px residual that is about 1/10 width.
  const double bar_px = std::pow(10.0, std::floor(std::log10(0.1 * w / scale)));
  const cv::Point a(20, h + 35), b2(20 + int(bar_px * scale), h + 35);
  cv::arrowedLine(img, a, b2, cv::Scalar(0, 0, 0), 2);
  char label[96];
  std::snprintf(label, sizeof label, "%g px residual (x%.0f)", bar_px, scale);
  cv::putText(img, label, b2 + cv::Point(10, 5), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(0, 0, 0), 1);
  return img;
}

} // namespace poscom
