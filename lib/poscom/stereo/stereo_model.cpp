#include "poscom/stereo/stereo_model.h"
#include "poscom/core/error.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace poscom {

StereoModel::~StereoModel() = default;

void check_image_size_range(int width_px, int height_px,
                            const std::string &source) {
  constexpr int kMaxSide = 65536;
  if (width_px <= 0 || height_px <= 0)
    throw Error(source + ": " +
                (width_px <= 0 ? "image_width" : "image_height") +
                ": image size must be positive");
  if (width_px > kMaxSide || height_px > kMaxSide)
    throw Error(source + ": " +
                (width_px > kMaxSide ? "image_width" : "image_height") +
                ": out of range (1.." + std::to_string(kMaxSide) + " px)");
}

void StereoModel::check_image_size(int width_px, int height_px,
                                   const std::string &what) const {
  if (!image_size_known() ||
      (width_px == image_width() && height_px == image_height()))
    return;
  throw Error(source_ + ": image_width: calibrated for " +
              std::to_string(image_width()) + "x" +
              std::to_string(image_height()) + ", " + what + " is " +
              std::to_string(width_px) + "x" + std::to_string(height_px));
}

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Optical centre of a 3x4 projection: its right null vector.
Eigen::Vector3d camera_centre(const Eigen::Matrix<double, 3, 4> &P) {
  const Eigen::Matrix3d M = P.leftCols<3>();
  return -M.inverse() * P.col(3);
}

// Positive when X lies in front of the camera (P's depth sign).
double depth_sign(const Eigen::Matrix<double, 3, 4> &P,
                  const Eigen::Vector3d &X) {
  const double w = P.row(2).dot(X.homogeneous());
  return w * (P.leftCols<3>().determinant() > 0 ? 1.0 : -1.0);
}

// Gauss-Newton on the 4 measured pixel coordinates; numeric Jacobian of
// project() so that one routine serves every model.
bool refine_point(const StereoModel &model, const Eigen::Vector2d px[2],
                  const TriangulationOptions &opts, Eigen::Vector3d &X) {
  for (int it = 0; it < opts.refine_iterations; ++it) {
    Eigen::Vector4d r;
    Eigen::Matrix<double, 4, 3> J;
    for (int v = 0; v < 2; ++v) {
      const auto p = model.project(v, X);
      if (!p)
        return false;
      r.segment<2>(2 * v) = *p - px[v];
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-4 * std::max(1.0, std::abs(X[k]) * 1e-3);
        Eigen::Vector3d Xp = X, Xm = X;
        Xp[k] += h;
        Xm[k] -= h;
        const auto pp = model.project(v, Xp), pm = model.project(v, Xm);
        if (!pp || !pm)
          return false;
        J.block<2, 1>(2 * v, k) = (*pp - *pm) / (2 * h);
      }
    }
    const Eigen::Vector3d step =
        (J.transpose() * J).ldlt().solve(-J.transpose() * r);
    if (!step.allFinite())
      return false;
    X += step;
    if (step.norm() < opts.step_tolerance_mm)
      break;
  }
  return X.allFinite();
}

} // namespace

std::optional<Eigen::Vector3d>
StereoModel::triangulate_linear_ideal(const Eigen::Vector2d &ideal_left,
                                      const Eigen::Vector2d &ideal_right,
                                      double *parallax_deg) const {
  // Thesis 5.3: per view u * P3 - P1 = 0 and v * P3 - P2 = 0, the four
  // equations in (x, y, z), written homogeneously and solved by SVD exactly
  // as cv::triangulatePoints does (no row scaling, so both agree).
  Eigen::Matrix4d A;
  const Eigen::Vector2d ideal[2] = {ideal_left, ideal_right};
  Eigen::Matrix<double, 3, 4> P[2];
  for (int v = 0; v < 2; ++v) {
    P[v] = projection_matrix(v);
    A.row(2 * v) = ideal[v].x() * P[v].row(2) - P[v].row(0);
    A.row(2 * v + 1) = ideal[v].y() * P[v].row(2) - P[v].row(1);
  }
  Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d Xh = svd.matrixV().col(3);
  if (!Xh.allFinite() || std::abs(Xh[3]) < 1e-12 * Xh.head<3>().norm())
    return std::nullopt; // point at infinity: parallel rays
  const Eigen::Vector3d X = Xh.head<3>() / Xh[3];
  for (int v = 0; v < 2; ++v)
    if (!(depth_sign(P[v], X) > 0))
      return std::nullopt;
  if (parallax_deg) {
    const Eigen::Vector3d a = X - camera_centre(P[0]);
    const Eigen::Vector3d b = X - camera_centre(P[1]);
    *parallax_deg = std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
  }
  return X;
}

std::optional<Triangulation>
StereoModel::triangulate(const Eigen::Vector2d &px_left,
                         const Eigen::Vector2d &px_right,
                         const TriangulationOptions &opts) const {
  if (!px_left.allFinite() || !px_right.allFinite())
    return std::nullopt;
  const auto il = undistort(0, px_left), ir = undistort(1, px_right);
  if (!il || !ir)
    return std::nullopt;
  Triangulation t;
  const auto X = triangulate_linear_ideal(*il, *ir, &t.parallax_deg);
  if (!X || t.parallax_deg < opts.min_parallax_deg)
    return std::nullopt;
  t.linear_mm = *X;
  t.point_mm = *X;
  const Eigen::Vector2d px[2] = {px_left, px_right};
  if (!refine_point(*this, px, opts, t.point_mm))
    return std::nullopt;
  double ss = 0;
  for (int v = 0; v < 2; ++v) {
    const auto p = project(v, t.point_mm);
    if (!p)
      return std::nullopt;
    ss += (*p - px[v]).squaredNorm();
  }
  t.reprojection_px = std::sqrt(ss / 4);
  return t;
}

double
StereoModel::epipolar_distance_px(const Eigen::Vector2d &px_left,
                                  const Eigen::Vector2d &px_right) const {
  const auto il = undistort(0, px_left), ir = undistort(1, px_right);
  if (!il || !ir)
    return std::numeric_limits<double>::infinity();
  // Line in the right view through the images of the left ray's centre
  // (the epipole) and of a point far along the ray.
  const Eigen::Matrix<double, 3, 4> P0 = projection_matrix(0);
  const Eigen::Matrix<double, 3, 4> P1 = projection_matrix(1);
  const Eigen::Vector3d C0 = camera_centre(P0);
  const Eigen::Vector3d dir = P0.leftCols<3>().inverse() * il->homogeneous();
  const Eigen::Vector3d e = P1 * C0.homogeneous();
  const Eigen::Vector3d d = P1.leftCols<3>() * dir; // vanishing point
  const Eigen::Vector3d line = e.cross(d);
  const double n = line.head<2>().norm();
  if (!(n > 0))
    return std::numeric_limits<double>::infinity();
  return std::abs(line.dot(ir->homogeneous())) / n;
}

namespace {

// One view of a model as the detector's EdgeLens; shares the model so the
// lens outlives neither the detector nor the model.
class ModelEdgeLens : public EdgeLens {
public:
  ModelEdgeLens(std::shared_ptr<const StereoModel> m, int view)
      : m_(std::move(m)), view_(view) {}
  std::optional<Eigen::Vector2d>
  raw_to_fit(const Eigen::Vector2d &raw_px) const override {
    return m_->undistort(view_, raw_px);
  }
  std::optional<Eigen::Vector2d>
  fit_to_raw(const Eigen::Vector2d &fit_px) const override {
    return m_->distort(view_, fit_px);
  }
  int image_width() const override { return m_->image_width(); }
  int image_height() const override { return m_->image_height(); }

private:
  std::shared_ptr<const StereoModel> m_;
  int view_;
};

} // namespace

std::shared_ptr<const EdgeLens> edge_lens(std::shared_ptr<const StereoModel> m,
                                          int view) {
  if (!m || (view != 0 && view != 1))
    throw Error("edge_lens: needs a model and view 0 or 1");
  return std::make_shared<ModelEdgeLens>(std::move(m), view);
}

} // namespace poscom
