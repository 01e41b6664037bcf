#include "poscom/stereo/pinhole_model.h"

#include "poscom/core/error.h"
#include "poscom/stereo/file_storage_fields.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>

namespace poscom {

namespace {

constexpr double kMaxFocalPx = 1e7;

} // namespace

void validate_pinhole_camera(const PinholeCamera &c, const std::string &source,
                             const std::string &name) {
  if (!c.K.allFinite() || !c.D.allFinite() || !c.D_more.allFinite())
    throw Error(source + ": " + name + ": not finite");
  if (!(c.K(0, 0) > 0) || !(c.K(1, 1) > 0) || c.K(1, 0) != 0 ||
      c.K(2, 0) != 0 || c.K(2, 1) != 0 || c.K(2, 2) != 1)
    throw Error(source + ": " + name +
                ": not a camera matrix [fx s cx; 0 fy cy; 0 0 1]");
  // Beyond this a lens is a telescope: the file is corrupt, and projections
  // would overflow to inf long before the pose checks could notice.
  if (c.K(0, 0) > kMaxFocalPx || c.K(1, 1) > kMaxFocalPx ||
      std::abs(c.K(0, 1)) > kMaxFocalPx || std::abs(c.K(0, 2)) > kMaxFocalPx ||
      std::abs(c.K(1, 2)) > kMaxFocalPx)
    throw Error(source + ": " + name +
                ": focal length or centre out of range (" + "> 1e7 px)");
}

void set_distortion(PinholeCamera &c, const std::vector<double> &d,
                    const std::string &source, const std::string &field) {
  if (c.set_distortion_coefficients(d))
    return;
  // Another count whose coefficients past k3 are all zero is the 5-term
  // model (files padded with zeros have always loaded).
  bool extra_zero = d.size() > 5;
  for (size_t i = 5; i < d.size(); ++i)
    extra_zero = extra_zero && d[i] == 0;
  if (!extra_zero)
    throw Error(source + ": " + field +
                ": expected 4, 5, 8, 12 or 14 coefficients (OpenCV's k1 k2 "
                "p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tau_x tau_y]]]]), got " +
                std::to_string(d.size()));
  c.set_distortion_coefficients({d.begin(), d.begin() + 5});
}

namespace {

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

} // namespace

double units_to_mm(const std::optional<std::string> &units,
                   Metres default_metres, const Eigen::Vector3d &T,
                   const std::string &source, const std::string &field,
                   const std::string &units_source) {
  const double baseline = T.norm();
  if (units) {
    if (*units == "mm")
      return 1.0;
    if (*units == "m")
      return 1000.0;
    throw Error(units_source + ": units: '" + *units + "' is not m or mm");
  }
  if (default_metres == Metres::yes) {
    // A metre format holding millimetres: 10 m is no stereo rig.
    if (baseline > 10)
      throw Error(source + ": " + field + ": baseline " +
                  format_number(baseline) +
                  " m looks like millimetres; if it is, add the line "
                  "'units: mm' to " +
                  units_source);
    return 1000.0;
  }
  if (baseline < kMetreLikeBaseline)
    throw Error(source + ": " + field + ": baseline " +
                format_number(baseline) +
                " looks like metres (POSCOM works in mm); if it is metres, "
                "add the line 'units: m' to " +
                units_source + ", if it really is mm, 'units: mm'");
  return 1.0;
}

PinholeCamera read_pinhole_camera(const cv::FileStorage &fs, int index,
                                  int width, int height,
                                  const std::string &source) {
  const std::string kname = "K" + std::to_string(index);
  const std::string mname = "M" + std::to_string(index);
  const std::string key =
      detail::has_key(fs, kname) || !detail::has_key(fs, mname) ? kname : mname;
  const std::vector<double> k = detail::read_values(fs, key, 9, source);
  PinholeCamera c;
  c.width = width;
  c.height = height;
  for (int i = 0; i < 9; ++i)
    c.K(i / 3, i % 3) = k[i];
  const std::string dname = "D" + std::to_string(index);
  const cv::Mat d = detail::read_mat(fs, dname, source);
  set_distortion(c, std::vector<double>(d.begin<double>(), d.end<double>()),
                 source, dname);
  validate_pinhole_camera(c, source, key);
  return c;
}

Eigen::Matrix3d read_rotation(const cv::FileStorage &fs,
                              const std::string &source) {
  cv::Mat r = detail::read_mat(fs, "R", source);
  if (r.total() == 3) {
    cv::Mat m;
    cv::Rodrigues(r.reshape(1, 3), m);
    r = m;
  } else if (r.total() != 9) {
    throw Error(source + ": R: expected 3x3 or a 3-vector");
  }
  r = r.reshape(1, 3);
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i)
    R(i / 3, i % 3) = r.at<double>(i / 3, i % 3);
  return R;
}

void read_image_size(const cv::FileStorage &fs, const std::string &source,
                     int &w, int &h) {
  if (!detail::has_key(fs, "image_width") &&
      detail::has_key(fs, "image_size")) {
    const auto s = detail::read_values(fs, "image_size", 2, source);
    for (double v : s) // casting beyond int's range is undefined
      if (v != std::round(v) || std::abs(v) > 65536)
        throw Error(source + ": image_size: not an image size in px");
    w = static_cast<int>(s[0]);
    h = static_cast<int>(s[1]);
  } else {
    w = detail::read_int(fs, "image_width", source);
    h = detail::read_int(fs, "image_height", source);
  }
  if (w <= 0 || h <= 0)
    throw Error(source + ": image_width: image size must be positive");
}

std::optional<std::string> read_units(const cv::FileStorage &fs,
                                      const std::string &source) {
  if (!detail::has_key(fs, "units"))
    return std::nullopt;
  if (!fs["units"].isString())
    throw Error(source + ": units: not a string (m or mm)");
  return static_cast<std::string>(fs["units"]);
}

PinholeStereoModel::PinholeStereoModel(PinholeStereo params,
                                       const std::string &source)
    : p_(std::move(params)) {
  source_ = source;
  validate_pinhole_camera(p_.left, source, "K1");
  validate_pinhole_camera(p_.right, source, "K2");
  // 0 x 0: the file gives no size (OpenCV's stereo_calib sample files).
  if (p_.left.width != 0 || p_.left.height != 0)
    check_image_size_range(p_.left.width, p_.left.height, source);
  if (p_.left.width != p_.right.width || p_.left.height != p_.right.height)
    throw Error(source + ": image_width: left and right image sizes differ");
  if (!p_.R.allFinite() || !p_.T.allFinite())
    throw Error(source + ": R: not finite");
  if ((p_.R * p_.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      p_.R.determinant() < 0)
    throw Error(source + ": R: not a rotation matrix");
  if (!(p_.T.norm() > 0))
    throw Error(source + ": T: zero baseline");
  if (p_.world_from_left && !p_.world_from_left->matrix().allFinite())
    throw Error(source + ": world_from_left: not finite");
}

std::optional<Eigen::Vector2d>
PinholeStereoModel::project(int view, const Eigen::Vector3d &X) const {
  if (view == 0)
    return p_.left.project(X);
  return p_.right.project(p_.R * X + p_.T);
}

std::optional<Eigen::Vector2d>
PinholeStereoModel::undistort(int view, const Eigen::Vector2d &px) const {
  const PinholeCamera &c = camera(view);
  const auto xn = c.pixel_to_normalized(px);
  if (!xn)
    return std::nullopt;
  return c.normalized_to_ideal_pixel(*xn);
}

std::optional<Eigen::Vector2d>
PinholeStereoModel::distort(int view, const Eigen::Vector2d &ideal_px) const {
  const PinholeCamera &c = camera(view);
  const Eigen::Matrix3d &K = c.K;
  const double y = (ideal_px.y() - K(1, 2)) / K(1, 1);
  const double x = (ideal_px.x() - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return c.normalized_to_ideal_pixel(c.distort({x, y}));
}

Eigen::Matrix<double, 3, 4>
PinholeStereoModel::projection_matrix(int view) const {
  Eigen::Matrix<double, 3, 4> Rt = Eigen::Matrix<double, 3, 4>::Zero();
  if (view == 0) {
    Rt.leftCols<3>().setIdentity();
    return p_.left.K * Rt;
  }
  Rt.leftCols<3>() = p_.R;
  Rt.col(3) = p_.T;
  return p_.right.K * Rt;
}

PinholeStereo read_pinhole_stereo(const cv::FileStorage &fs,
                                  const std::string &source) {
  int w = 0, h = 0;
  read_image_size(fs, source, w, h);
  PinholeStereo p;
  p.left = read_pinhole_camera(fs, 1, w, h, source);
  p.right = read_pinhole_camera(fs, 2, w, h, source);
  p.R = read_rotation(fs, source);
  const auto t = detail::read_values(fs, "T", 3, source);
  p.T = Eigen::Vector3d(t[0], t[1], t[2]);
  p.T *=
      units_to_mm(read_units(fs, source), Metres::no, p.T, source, "T", source);
  if (detail::has_key(fs, "world_from_left")) {
    const auto m = detail::read_values(fs, "world_from_left", 16, source);
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i)
      M(i / 4, i % 4) = m[i];
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
      throw Error(source + ": world_from_left: not a rigid 4x4 transform");
    p.world_from_left = Eigen::Isometry3d(M);
  }
  return p;
}

void write_pinhole_stereo(cv::FileStorage &fs, const PinholeStereo &p) {
  fs << "model"
     << "pinhole";
  if (p.left.width > 0) // a model that does not know it writes no size
    fs << "image_width" << p.left.width << "image_height" << p.left.height;
  fs << "units"
     << "mm";
  fs << "K1" << detail::to_cv(p.left.K);
  fs << "D1" << detail::to_cv(p.left.distortion_coefficients().transpose());
  fs << "K2" << detail::to_cv(p.right.K);
  fs << "D2" << detail::to_cv(p.right.distortion_coefficients().transpose());
  fs << "R" << detail::to_cv(p.R);
  fs << "T" << detail::to_cv(p.T);
  if (p.world_from_left)
    fs << "world_from_left" << detail::to_cv(p.world_from_left->matrix());
}

} // namespace poscom
