#include "poscom/stereo/foreign_calibration.h"

#include "poscom/core/error.h"
#include "poscom/stereo/file_storage_fields.h"
#include "poscom/stereo/file_storage_open.h"
#include "poscom/stereo/pinhole_model.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <sys/stat.h>
#include <vector>

namespace poscom {

namespace {

// ------------------------------------------------------------ field reads

bool present(const cv::FileNode &n) { return !n.empty() && !n.isNone(); }

void append_number(const cv::FileNode &n, std::vector<double> &out,
                   const std::string &source, const std::string &field) {
  if (!n.isReal() && !n.isInt())
    throw Error(source + ": " + field + ": not a list of numbers");
  out.push_back(static_cast<double>(n));
}

// Exactly `count` finite numbers from a list, a list of lists (Kalibr's
// 4x4), a ROS matrix {rows, cols, data} or an OpenCV matrix.
std::vector<double> node_values(const cv::FileNode &node, size_t count,
                                const std::string &source,
                                const std::string &field) {
  if (!present(node))
    throw Error(source + ": " + field + ": missing");
  std::vector<double> v;
  if (node.isMap() && present(node["data"]) && !present(node["dt"])) {
    const cv::FileNode rows = node["rows"], cols = node["cols"];
    v = node_values(node["data"], count, source, field);
    if (rows.isInt() && cols.isInt() &&
        double(int(rows)) * double(int(cols)) != double(count))
      throw Error(source + ": " + field + ": rows x cols (" +
                  std::to_string(int(rows)) + " x " +
                  std::to_string(int(cols)) + ") is not " +
                  std::to_string(count) + " values");
    return v;
  }
  if (node.isMap()) { // an OpenCV matrix: rows x cols must match its data
    if (!node["rows"].isInt() || !node["cols"].isInt() ||
        !node["data"].isSeq() ||
        double(int(node["rows"])) * double(int(node["cols"])) !=
            double(node["data"].size()))
      throw Error(source + ": " + field + ": not a numeric matrix");
    for (const cv::FileNode &x : node["data"])
      append_number(x, v, source, field);
  } else if (node.isSeq()) {
    for (const cv::FileNode &x : node) {
      if (x.isSeq()) {
        for (const cv::FileNode &y : x)
          append_number(y, v, source, field);
      } else {
        append_number(x, v, source, field);
      }
    }
  } else {
    append_number(node, v, source, field);
  }
  if (v.size() != count)
    throw Error(source + ": " + field + ": expected " + std::to_string(count) +
                " values, got " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x))
      throw Error(source + ": " + field + ": not finite");
  return v;
}

// Any number of values (distortion coefficients).
std::vector<double> node_list(const cv::FileNode &node,
                              const std::string &source,
                              const std::string &field) {
  if (!present(node))
    throw Error(source + ": " + field + ": missing");
  const cv::FileNode data =
      node.isMap() && present(node["data"]) ? node["data"] : node;
  const size_t n = data.isSeq() ? data.size() : 1;
  if (n > 64)
    throw Error(source + ": " + field + ": " + std::to_string(n) +
                " values are no distortion model");
  return node_values(node, n, source, field);
}

std::optional<std::string> node_string(const cv::FileNode &node,
                                       const std::string &source,
                                       const std::string &field) {
  if (!present(node))
    return std::nullopt;
  if (!node.isString())
    throw Error(source + ": " + field + ": not a string");
  return static_cast<std::string>(node);
}

int node_size(const cv::FileNode &node, const std::string &source,
              const std::string &field) {
  const double v = node_values(node, 1, source, field)[0];
  if (v != std::round(v) || v < 0 || v > 65536)
    throw Error(source + ": " + field + ": not an image size in px");
  return static_cast<int>(v);
}

Eigen::Matrix3d matrix3(const std::vector<double> &v) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i)
    m(i / 3, i % 3) = v[i];
  return m;
}

void check_rotation(const Eigen::Matrix3d &R, const std::string &source,
                    const std::string &field) {
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      R.determinant() < 0)
    throw Error(source + ": " + field + ": not a rotation matrix");
}

// camera_calibration writes 5 decimals: its rectification matrices are
// rotations to ~1e-5 only. The nearest rotation (SVD) replaces them, so
// that R = R2^T R1 passes the model's 1e-6 check; further off is an error.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d &R,
                                 const std::string &source,
                                 const std::string &field) {
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
      R.determinant() < 0)
    throw Error(source + ": " + field + ": not a rotation matrix");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU |
                                                     Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

void check_size(int w, int h, const std::string &source) {
  if ((w == 0) != (h == 0))
    throw Error(source + ": " +
                std::string(w == 0 ? "image_width" : "image_height") +
                ": zero while the other side is not");
}

// ---------------------------------------------------- OpenCV stereo_calib

// intrinsics.yml (M1 D1 M2 D2) + extrinsics.yml (R T; R1 R2 P1 P2 Q are the
// rectification, derived from these and not needed).
PinholeStereo read_opencv_sample(const cv::FileStorage &in,
                                 const std::string &in_path,
                                 const cv::FileStorage &ex,
                                 const std::string &ex_path) {
  int w = 0, h = 0; // the sample writes no size: the stream gives it
  if (detail::has_key(in, "image_width") || detail::has_key(in, "image_size"))
    read_image_size(in, in_path, w, h);
  PinholeStereo p;
  p.left = read_pinhole_camera(in, 1, w, h, in_path);
  p.right = read_pinhole_camera(in, 2, w, h, in_path);
  p.R = read_rotation(ex, ex_path);
  check_rotation(p.R, ex_path, "R");
  const auto t = detail::read_values(ex, "T", 3, ex_path);
  p.T = Eigen::Vector3d(t[0], t[1], t[2]);
  p.T *= units_to_mm(read_units(ex, ex_path), Metres::no, p.T, ex_path, "T",
                     ex_path);
  return p;
}

// ----------------------------------------------------------- ROS camera_info

struct CameraInfo {
  PinholeCamera camera;
  Eigen::Matrix3d rectification = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> projection;
  std::optional<std::string> units;
};

void read_ros_distortion(const cv::FileStorage &fs, const std::string &path,
                         PinholeCamera &c) {
  const std::vector<double> d =
      node_list(fs["distortion_coefficients"], path, "distortion_coefficients");
  const auto model =
      node_string(fs["distortion_model"], path, "distortion_model");
  const bool plumb_bob = !model || *model == "plumb_bob";
  if (model && *model != "plumb_bob" && *model != "rational_polynomial")
    throw Error(path + ": distortion_model: '" + *model +
                "' is not plumb_bob or rational_polynomial");
  if (model && plumb_bob && d.size() != 4 && d.size() != 5)
    throw Error(path +
                ": distortion_coefficients: plumb_bob has 5 "
                "coefficients, got " +
                std::to_string(d.size()));
  if (model && !plumb_bob && d.size() != 8)
    throw Error(path +
                ": distortion_coefficients: rational_polynomial has "
                "8 coefficients, got " +
                std::to_string(d.size()));
  set_distortion(c, d, path, "distortion_coefficients");
}

CameraInfo read_camera_info(const std::string &path) {
  const cv::FileStorage fs = detail::open_plain_yaml(path);
  CameraInfo info;
  detail::with_read_errors(path, [&] {
    PinholeCamera &c = info.camera;
    c.width = node_size(fs["image_width"], path, "image_width");
    c.height = node_size(fs["image_height"], path, "image_height");
    check_size(c.width, c.height, path);
    c.K = matrix3(node_values(fs["camera_matrix"], 9, path, "camera_matrix"));
    read_ros_distortion(fs, path, c);
    validate_pinhole_camera(c, path, "camera_matrix");
    if (present(fs["rectification_matrix"]))
      info.rectification = matrix3(node_values(fs["rectification_matrix"], 9,
                                               path, "rectification_matrix"));
    info.rectification =
        nearest_rotation(info.rectification, path, "rectification_matrix");
    const auto P =
        node_values(fs["projection_matrix"], 12, path, "projection_matrix");
    for (int i = 0; i < 12; ++i)
      info.projection(i / 4, i % 4) = P[i];
    info.units = node_string(fs["units"], path, "units");
  });
  return info;
}

// Offset of the rectified camera from the rectified left one: P = K' [I | t]
// (cv::stereoRectify, ROS: P(0,3) = -fx' * baseline).
Eigen::Vector3d rectified_offset(const CameraInfo &c, const std::string &path) {
  const Eigen::Matrix3d Kp = c.projection.leftCols<3>();
  if (!(std::abs(Kp.determinant()) > 0))
    throw Error(path + ": projection_matrix: its left 3x3 is singular");
  return Kp.inverse() * c.projection.col(3);
}

// X_rect = R_rect X_cam; X_rect2 = X_rect1 + (t2 - t1), so with X_right =
// R X_left + T: R = R2^T R1, T = R2^T (t2 - t1).
PinholeStereo ros_pair(const CameraInfo &left, const std::string &left_path,
                       const CameraInfo &right, const std::string &right_path) {
  PinholeStereo p;
  p.left = left.camera;
  p.right = right.camera;
  const Eigen::Vector3d t =
      rectified_offset(right, right_path) - rectified_offset(left, left_path);
  if (!(t.norm() > 0))
    throw Error(right_path + ": projection_matrix: no baseline (P(0,3) and "
                             "P(1,3) are 0): not the second camera of a stereo "
                             "pair; give R and T as a third file");
  if (t.x() > 0 && std::abs(t.x()) > std::abs(t.y()))
    throw Error(right_path +
                ": projection_matrix: P(0,3) > 0: this camera "
                "is left of " +
                left_path + "; give the left camera's file first");
  p.R = right.rectification.transpose() * left.rectification;
  p.T = right.rectification.transpose() * t;
  const auto units = right.units ? right.units : left.units;
  const std::string &units_file =
      right.units || !left.units ? right_path : left_path;
  p.T *= units_to_mm(units, Metres::yes, p.T, right_path, "projection_matrix",
                     units_file);
  return p;
}

// ------------------------------------------------------------------ Kalibr

PinholeCamera kalibr_camera(const cv::FileNode &cam, const std::string &path,
                            const std::string &name) {
  const auto model =
      node_string(cam["camera_model"], path, name + ".camera_model");
  if (model && *model != "pinhole")
    throw Error(path + ": " + name + ".camera_model: '" + *model +
                "' is not pinhole");
  const auto dist =
      node_string(cam["distortion_model"], path, name + ".distortion_model");
  if (dist && *dist != "radtan" && *dist != "none")
    throw Error(path + ": " + name + ".distortion_model: '" + *dist +
                "' is not radtan");
  PinholeCamera c;
  const auto f = node_values(cam["intrinsics"], 4, path, name + ".intrinsics");
  c.K << f[0], 0, f[2], 0, f[1], f[3], 0, 0, 1;
  if (!dist || *dist == "radtan") // k1 k2 r1 r2 = OpenCV's k1 k2 p1 p2
    set_distortion(c,
                   node_values(cam["distortion_coeffs"], 4, path,
                               name + ".distortion_coeffs"),
                   path, name + ".distortion_coeffs");
  const auto res =
      node_values(cam["resolution"], 2, path, name + ".resolution");
  for (double v : res)
    if (v != std::round(v) || v < 1 || v > 65536)
      throw Error(path + ": " + name + ".resolution: not an image size in px");
  c.width = static_cast<int>(res[0]);
  c.height = static_cast<int>(res[1]);
  validate_pinhole_camera(c, path, name + ".intrinsics");
  return c;
}

// ------------------------------------------------------------------- lists

std::vector<std::string> split_list(const std::string &spec) {
  std::vector<std::string> parts;
  std::istringstream in(spec);
  for (std::string part; std::getline(in, part, ',');) {
    const auto a = part.find_first_not_of(" \t");
    const auto b = part.find_last_not_of(" \t");
    parts.push_back(a == std::string::npos ? "" : part.substr(a, b - a + 1));
  }
  if (!spec.empty() && spec.back() == ',')
    parts.push_back("");
  return parts;
}

enum class FileKind { intrinsics, extrinsics, camera_info, other };

FileKind kind_of(const cv::FileStorage &fs) {
  if (detail::has_key(fs, "camera_matrix"))
    return FileKind::camera_info;
  if (detail::has_key(fs, "M1") || detail::has_key(fs, "K1"))
    return FileKind::intrinsics;
  if (detail::has_key(fs, "R") && detail::has_key(fs, "T"))
    return FileKind::extrinsics;
  return FileKind::other;
}

const char *const kListForms =
    "a list is intrinsics.yml,extrinsics.yml (OpenCV's stereo_calib), "
    "left.yaml,right.yaml or left.yaml,right.yaml,extrinsics.yml (ROS "
    "camera_info)";

PinholeStereo read_list(const std::vector<std::string> &parts,
                        const std::string &spec) {
  if (parts.size() < 2 || parts.size() > 3)
    throw Error(spec + ": " + std::to_string(parts.size()) +
                " files: " + kListForms);
  for (const std::string &p : parts)
    if (p.empty())
      throw Error(spec + ": an empty file name in the list");
  std::vector<cv::FileStorage> fs;
  std::vector<FileKind> kind;
  for (const std::string &p : parts) {
    fs.push_back(detail::open_plain_yaml(p));
    detail::with_read_errors(p, [&] { kind.push_back(kind_of(fs.back())); });
  }
  PinholeStereo out;
  detail::with_read_errors(spec, [&] {
    if (parts.size() == 2 && kind[0] == FileKind::intrinsics &&
        kind[1] == FileKind::extrinsics) {
      out = read_opencv_sample(fs[0], parts[0], fs[1], parts[1]);
    } else if (parts.size() == 2 && kind[0] == FileKind::extrinsics &&
               kind[1] == FileKind::intrinsics) {
      out = read_opencv_sample(fs[1], parts[1], fs[0], parts[0]);
    } else if (kind[0] == FileKind::camera_info &&
               kind[1] == FileKind::camera_info &&
               (parts.size() == 2 || kind[2] == FileKind::extrinsics)) {
      fs.clear(); // each camera_info is read again by its own reader
      const CameraInfo l = read_camera_info(parts[0]);
      const CameraInfo r = read_camera_info(parts[1]);
      if (parts.size() == 2) {
        out = ros_pair(l, parts[0], r, parts[1]);
      } else {
        const cv::FileStorage ex = detail::open_plain_yaml(parts[2]);
        out.left = l.camera;
        out.right = r.camera;
        out.R = read_rotation(ex, parts[2]);
        check_rotation(out.R, parts[2], "R");
        const auto t = detail::read_values(ex, "T", 3, parts[2]);
        out.T = Eigen::Vector3d(t[0], t[1], t[2]);
        out.T *= units_to_mm(read_units(ex, parts[2]), Metres::no, out.T,
                             parts[2], "T", parts[2]);
      }
    } else {
      for (size_t i = 0; i < parts.size(); ++i)
        if (kind[i] == FileKind::other)
          throw Error(parts[i] +
                      ": M1, R and T, or camera_matrix: missing (neither "
                      "intrinsics, extrinsics nor ROS camera_info); " +
                      kListForms);
      throw Error(spec + ": these files do not make a pair: " + kListForms);
    }
  });
  return out;
}

std::shared_ptr<const StereoModel> finish(PinholeStereo p,
                                          const std::string &source) {
  if (p.left.width != p.right.width || p.left.height != p.right.height)
    throw Error(source + ": image_width: left " + std::to_string(p.left.width) +
                "x" + std::to_string(p.left.height) + " and right " +
                std::to_string(p.right.width) + "x" +
                std::to_string(p.right.height) + " image sizes differ");
  return std::make_shared<PinholeStereoModel>(std::move(p), source);
}

} // namespace

bool is_calibration_list(const std::string &spec) {
  if (spec.find(',') == std::string::npos)
    return false;
  struct stat st {};
  return stat(spec.c_str(), &st) != 0; // a file named with a comma is one
}

std::shared_ptr<const StereoModel>
load_calibration_list(const std::string &spec) {
  return finish(read_list(split_list(spec), spec), spec);
}

namespace {

// A plain YAML file (no OpenCV header) with the top-level field `key:`.
bool plain_yaml_with(const std::string &path, const std::string &key) {
  const std::string text = detail::read_text_file(path);
  if (text.rfind("%YAML", 0) == 0 || text.rfind("{", 0) == 0 ||
      text.rfind("<?xml", 0) == 0)
    return false;
  return text.rfind(key + ":", 0) == 0 ||
         text.find("\n" + key + ":") != std::string::npos;
}

} // namespace

bool is_kalibr_camchain(const std::string &path) {
  return plain_yaml_with(path, "cam0");
}

bool is_camera_info(const std::string &path) {
  return plain_yaml_with(path, "camera_matrix");
}

std::shared_ptr<const StereoModel>
load_kalibr_camchain(const std::string &path) {
  const cv::FileStorage fs = detail::open_plain_yaml(path);
  std::shared_ptr<const StereoModel> model;
  detail::with_read_errors(path,
                           [&] { model = read_kalibr_camchain(fs, path); });
  return model;
}

std::shared_ptr<const StereoModel>
read_kalibr_camchain(const cv::FileStorage &fs, const std::string &path) {
  for (const char *cam : {"cam0", "cam1"})
    if (!fs[cam].isMap())
      throw Error(path + ": " + cam +
                  ": missing (Kalibr's camchain.yaml has "
                  "cam0 and cam1)");
  PinholeStereo p;
  p.left = kalibr_camera(fs["cam0"], path, "cam0");
  p.right = kalibr_camera(fs["cam1"], path, "cam1");
  // T_cn_cnm1: cam0 -> cam1, X_cam1 = T X_cam0, metres.
  const auto m =
      node_values(fs["cam1"]["T_cn_cnm1"], 16, path, "cam1.T_cn_cnm1");
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i)
    M(i / 4, i % 4) = m[i];
  if (M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw Error(path + ": cam1.T_cn_cnm1: last row is not 0 0 0 1");
  p.R = M.topLeftCorner<3, 3>();
  check_rotation(p.R, path, "cam1.T_cn_cnm1");
  p.T = M.topRightCorner<3, 1>();
  p.T *= units_to_mm(node_string(fs["units"], path, "units"), Metres::yes, p.T,
                     path, "cam1.T_cn_cnm1", path);
  return finish(std::move(p), path);
}

} // namespace poscom
