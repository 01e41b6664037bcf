// Calibration files of other tools (OpenCV's stereo_calib sample, ROS
// camera_info, Kalibr), each written from one known pinhole rig: loaded, they
// must give the same poses as POSCOM's own file of that rig. Also the units
// rule, the refusals (each naming file and field) and OpenCV's 8, 12 and
// 14 distortion coefficients.
#include "error_of.h"
#include "poscom/core/error.h"
#include "poscom/core/facing_pose.h"
#include "poscom/stereo/locator.h"
#include "stereo_fixtures.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <opencv2/calib3d.hpp>
#include <sstream>
#include <sys/stat.h>

using namespace poscom;
using poscom::test::error_of;

namespace {

const std::string kDir = "/tmp/poscom_foreign_calibration";

std::string path_of(const std::string &name) {
  mkdir(kDir.c_str(), 0755);
  return kDir + "/" + name;
}

std::string write(const std::string &name, const std::string &text) {
  const std::string path = path_of(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read(const std::string &path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

cv::Mat cvm(const Eigen::MatrixXd &m) {
  cv::Mat out(int(m.rows()), int(m.cols()), CV_64F);
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c)
      out.at<double>(r, c) = m(r, c);
  return out;
}

// The rig of every file: 300 mm baseline, converging; the left lens has
// OpenCV's rational terms (the stereo_calib sample fits CALIB_RATIONAL_MODEL).
PinholeStereo rig(bool rational = true) {
  PinholeStereo p = test::make_rig(300, 1500, 1280, 1024, -0.05);
  if (rational)
    p.left.D_more.head<3>() << 0.004, -0.002, 0.001;
  return p;
}

// ------------------------------------------------------------ the writers

// As OpenCV 4.6's samples/cpp/stereo_calib.cpp writes them (its
// distCoeffs are 1x8 with CALIB_RATIONAL_MODEL; T in the unit of its
// square size).
std::string write_opencv_sample(const PinholeStereo &p, const std::string &tag,
                                double t_scale = 1.0) {
  const cv::Mat M1 = cvm(p.left.K), M2 = cvm(p.right.K);
  Eigen::VectorXd d1(8), d2(8);
  d1 << p.left.D, p.left.D_more.head<3>();
  d2 << p.right.D, p.right.D_more.head<3>();
  const cv::Mat D1 = cvm(d1.transpose()), D2 = cvm(d2.transpose());
  const std::string in = path_of(tag + "_intrinsics.yml");
  const std::string ex = path_of(tag + "_extrinsics.yml");
  cv::FileStorage fs(in, cv::FileStorage::WRITE);
  fs << "M1" << M1 << "D1" << D1 << "M2" << M2 << "D2" << D2;
  fs.release();
  const cv::Mat R = cvm(p.R), T = cvm(p.T * t_scale);
  cv::Mat R1, R2, P1, P2, Q;
  const cv::Size size(p.left.width, p.left.height);
  cv::Rect roi[2];
  cv::stereoRectify(M1, D1, M2, D2, size, R, T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, 1, size, &roi[0], &roi[1]);
  fs.open(ex, cv::FileStorage::WRITE);
  fs << "R" << R << "T" << T << "R1" << R1 << "R2" << R2 << "P1" << P1 << "P2"
     << P2 << "Q" << Q;
  fs.release();
  return in + "," + ex;
}

// Full precision; camera_calibration writes 5 decimals (ros_decimals = 5),
// too few for 1e-6 mm.
int ros_decimals = -1;

std::string numbers(const cv::Mat &m) {
  std::ostringstream s;
  if (ros_decimals < 0)
    s.precision(17);
  else
    s << std::fixed << std::setprecision(ros_decimals);
  for (int i = 0; i < int(m.total()); ++i)
    s << (i ? ", " : "") << m.at<double>(i);
  return s.str();
}

std::string ros_matrix(const std::string &key, const cv::Mat &m) {
  return key + ":\n  rows: " + std::to_string(m.rows) +
         "\n  cols: " + std::to_string(m.cols) + "\n  data: [" + numbers(m) +
         "]\n";
}

// camera_info as ROS's camera_calibration writes it (no YAML header).
std::string camera_info(const PinholeCamera &c, const std::string &name,
                        const cv::Mat &rect, const cv::Mat &proj) {
  const Eigen::VectorXd d = c.distortion_coefficients();
  const bool rational = d.size() > 5;
  return "image_width: " + std::to_string(c.width) +
         "\nimage_height: " + std::to_string(c.height) +
         "\ncamera_name: " + name + "\n" +
         ros_matrix("camera_matrix", cvm(c.K)) + "distortion_model: " +
         (rational ? "rational_polynomial" : "plumb_bob") + "\n" +
         ros_matrix("distortion_coefficients",
                    cvm(d.head(rational ? 8 : 5).transpose())) +
         ros_matrix("rectification_matrix", rect) +
         ros_matrix("projection_matrix", proj);
}

// The two camera_info files of a stereo calibration; T in metres as ROS.
std::string write_ros(const PinholeStereo &p, const std::string &tag) {
  const cv::Mat M1 = cvm(p.left.K), M2 = cvm(p.right.K);
  const cv::Mat D1 = cvm(p.left.distortion_coefficients().transpose());
  const cv::Mat D2 = cvm(p.right.distortion_coefficients().transpose());
  cv::Mat R1, R2, P1, P2, Q;
  const cv::Size size(p.left.width, p.left.height);
  cv::stereoRectify(M1, D1, M2, D2, size, cvm(p.R), cvm(p.T / 1000), R1, R2, P1,
                    P2, Q, cv::CALIB_ZERO_DISPARITY, 0, size);
  return write(tag + "_left.yaml",
               camera_info(p.left, "narrow_stereo/left", R1, P1)) +
         "," +
         write(tag + "_right.yaml",
               camera_info(p.right, "narrow_stereo/right", R2, P2));
}

std::string kalibr_camera(const PinholeCamera &c, int n) {
  std::ostringstream s;
  s.precision(17);
  s << "  cam_overlaps: [" << 1 - n << "]\n  camera_model: pinhole\n"
    << "  distortion_coeffs: [" << c.D[0] << ", " << c.D[1] << ", " << c.D[2]
    << ", " << c.D[3] << "]\n  distortion_model: radtan\n"
    << "  intrinsics: [" << c.K(0, 0) << ", " << c.K(1, 1) << ", " << c.K(0, 2)
    << ", " << c.K(1, 2) << "]\n  resolution: [" << c.width << ", " << c.height
    << "]\n  rostopic: /cam" << n << "/image_raw\n";
  return s.str();
}

// camchain.yaml as Kalibr writes it (PyYAML: lists under a key at the key's
// indentation); T_cn_cnm1 in metres unless t_scale says otherwise.
std::string kalibr_text(const PinholeStereo &p, double t_scale = 1e-3) {
  std::ostringstream s;
  s.precision(17);
  s << "cam0:\n" << kalibr_camera(p.left, 0) << "cam1:\n  T_cn_cnm1:\n";
  for (int r = 0; r < 3; ++r)
    s << "  - [" << p.R(r, 0) << ", " << p.R(r, 1) << ", " << p.R(r, 2) << ", "
      << p.T[r] * t_scale << "]\n";
  s << "  - [0.0, 0.0, 0.0, 1.0]\n" << kalibr_camera(p.right, 1);
  return s.str();
}

// ------------------------------------------------------------ the checks

std::string load_error(const std::string &spec) {
  return error_of([&] { load_stereo_calibration(spec); });
}

void expect_names(const std::string &msg, const std::string &file,
                  const std::string &field, const std::string &problem = "") {
  EXPECT_NE(msg.find(file + ": " + field + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find(problem), std::string::npos) << msg;
}

// Three targets seen by the true rig, exactly projected.
struct Scene {
  ViewDetections left, right;
  std::vector<Eigen::Isometry3d> truth;
};

Scene scene(const StereoModel &truth) {
  Scene s;
  s.truth = {facing_pose({40, -30, 1000}, 25, 0, 15),
             facing_pose({-150, -60, 950}, 10, 0, 5),
             facing_pose({120, 80, 1100}, -40, 0, -10)};
  const int ids[3] = {4, 6, 8};
  for (int k = 0; k < 3; ++k) {
    s.left.targets.push_back(
        test::projected_detection(truth, 0, ids[k], s.truth[k]));
    s.right.targets.push_back(
        test::projected_detection(truth, 1, ids[k], s.truth[k]));
  }
  return s;
}

FramePoses locate(std::shared_ptr<const StereoModel> m, const Scene &s) {
  return Locator(std::move(m), Catalog::thesis_default())
      .locate(s.left, s.right);
}

// The poses of `spec` against those of POSCOM's own file of the same rig;
// returns the largest difference (mm) of any vertex.
double pose_difference_mm(const std::string &spec, const PinholeStereo &p) {
  const std::string merged = path_of("merged.yml");
  save_stereo_calibration(PinholeStereoModel(p), merged);
  const auto reference = load_stereo_calibration(merged);
  const Scene s = scene(*reference);
  const FramePoses want = locate(reference, s);
  const FramePoses got = locate(load_stereo_calibration(spec), s);
  EXPECT_EQ(want.targets.size(), 3u);
  EXPECT_EQ(got.targets.size(), want.targets.size());
  EXPECT_EQ(got.reference, "left-camera");
  double worst = 0;
  for (size_t k = 0; k < std::min(got.targets.size(), want.targets.size());
       ++k) {
    EXPECT_EQ(got.targets[k].id, want.targets[k].id);
    for (int i = 0; i < TargetGeometry::kVertexCount; ++i)
      worst = std::max(worst, (got.targets[k].vertices_mm[i] -
                               want.targets[k].vertices_mm[i])
                                  .norm());
    worst = std::max(
        worst,
        (got.targets[k].position_mm() - want.targets[k].position_mm()).norm());
  }
  std::printf("%s: poses differ by %.3g mm at most\n", spec.c_str(), worst);
  return worst;
}

void append(const std::string &path, const std::string &text) {
  std::ofstream(path, std::ios::app) << text;
}

} // namespace

// ------------------------------------------------- OpenCV stereo_calib
TEST(OpenCvSample, SamePosesAsThePinholeFile) {
  const PinholeStereo p = rig();
  const std::string spec = write_opencv_sample(p, "sample");
  EXPECT_LT(pose_difference_mm(spec, p), 1e-6);
  const auto m = load_stereo_calibration(spec);
  EXPECT_EQ(m->source(), spec);
  EXPECT_EQ(dynamic_cast<const PinholeStereoModel &>(*m)
                .camera(0)
                .distortion_coefficients()
                .size(),
            8);
  // Either order, and spaces after the comma.
  const std::string in = spec.substr(0, spec.find(','));
  const std::string ex = spec.substr(spec.find(',') + 1);
  EXPECT_LT(pose_difference_mm(ex + ", " + in, p), 1e-6);
}

TEST(OpenCvSample, ImageSizeUnknownUntilTheStreamGivesIt) {
  const auto m = load_stereo_calibration(write_opencv_sample(rig(), "size"));
  EXPECT_FALSE(m->image_size_known());
  EXPECT_EQ(m->image_width(), 0);
  EXPECT_NO_THROW(m->check_image_size(1280, 1024, "stream"));
  EXPECT_NO_THROW(m->check_image_size(640, 480, "stream"));
  // A POSCOM file of it writes no size and loads no size.
  save_stereo_calibration(*m, path_of("unknown_size.yml"));
  EXPECT_EQ(read(path_of("unknown_size.yml")).find("image_width"),
            std::string::npos);
}

TEST(OpenCvSample, MetresRefusedUnlessTheFileSaysSo) {
  const PinholeStereo p = rig();
  const std::string spec = write_opencv_sample(p, "metres", 1e-3);
  const std::string ex = spec.substr(spec.find(',') + 1);
  const std::string msg = load_error(spec);
  expect_names(msg, ex, "T", "baseline 0.3 looks like metres");
  EXPECT_NE(msg.find("'units: m'"), std::string::npos) << msg;
  append(ex, "units: m\n");
  EXPECT_LT(pose_difference_mm(spec, p), 1e-6);
  // mm said outright: a 3 mm baseline is taken as it is.
  PinholeStereo tiny = rig();
  tiny.T *= 0.01;
  const std::string tiny_spec = write_opencv_sample(tiny, "tiny");
  expect_names(load_error(tiny_spec), tiny_spec.substr(tiny_spec.find(',') + 1),
               "T", "looks like metres");
  append(tiny_spec.substr(tiny_spec.find(',') + 1), "units: mm\n");
  EXPECT_NEAR(dynamic_cast<const PinholeStereoModel &>(
                  *load_stereo_calibration(tiny_spec))
                  .params()
                  .T.norm(),
              3.0, 1e-9);
}

TEST(OpenCvSample, RefusalsNameFileAndField) {
  const std::string spec = write_opencv_sample(rig(), "bad");
  const std::string in = spec.substr(0, spec.find(','));
  const std::string ex = spec.substr(spec.find(',') + 1);
  const std::string good_in = read(in), good_ex = read(ex);
  // Six coefficients are none of OpenCV's models.
  cv::FileStorage fs(in, cv::FileStorage::WRITE);
  fs << "M1" << cvm(rig().left.K) << "D1"
     << cvm(Eigen::Matrix<double, 1, 6>(0.1, 0, 0, 0, 0, 0.2)) << "M2"
     << cvm(rig().right.K) << "D2" << cvm(rig().right.D.transpose());
  fs.release();
  expect_names(load_error(spec), in, "D1", "expected 4, 5, 8, 12 or 14");
  std::ofstream(in) << good_in;
  // R scaled: not a rotation.
  fs.open(ex, cv::FileStorage::WRITE);
  fs << "R" << cvm(2 * rig().R) << "T" << cvm(rig().T);
  fs.release();
  expect_names(load_error(spec), ex, "R", "not a rotation");
  fs.open(ex, cv::FileStorage::WRITE);
  fs << "R" << cvm(rig().R);
  fs.release();
  expect_names(load_error(spec), ex, "M1, R and T, or camera_matrix",
               "missing");
  std::ofstream(ex) << good_ex;
  const std::string missing = path_of("missing.yml");
  EXPECT_NE(load_error(in + "," + missing).find(missing + ": cannot read file"),
            std::string::npos);
  EXPECT_NE(load_error(in + ",,").find(in + ",,: an empty file name"),
            std::string::npos);
  // One file of a pair alone: the message says what to give.
  expect_names(load_error(in), in, "R", "give both files");
}

// -------------------------------------------------------------- ROS
TEST(RosCameraInfo, PairSamePosesAsThePinholeFile) {
  const PinholeStereo p = rig(false);
  const std::string spec = write_ros(p, "ros");
  EXPECT_LT(pose_difference_mm(spec, p), 1e-6);
  const auto m = load_stereo_calibration(spec);
  EXPECT_EQ(m->image_width(), 1280);
  EXPECT_EQ(m->image_height(), 1024);
  // rational_polynomial: 8 coefficients.
  const PinholeStereo r = rig(true);
  EXPECT_LT(pose_difference_mm(write_ros(r, "ros8"), r), 1e-6);
}

// As camera_calibration writes them, 5 decimals: rectification matrices
// are rotations to 1e-5 only, and the poses move by a few micrometres.
TEST(RosCameraInfo, FiveDecimalsAsCameraCalibrationWritesThem) {
  const PinholeStereo p = rig(false);
  ros_decimals = 5;
  const std::string spec = write_ros(p, "ros5");
  ros_decimals = -1;
  EXPECT_LT(pose_difference_mm(spec, p), 0.05);
}

TEST(RosCameraInfo, WithExtrinsicsAsAThirdFile) {
  const PinholeStereo p = rig(false);
  const std::string pair = write_ros(p, "ros3");
  const std::string ex = path_of("ros3_extrinsics.yml");
  cv::FileStorage fs(ex, cv::FileStorage::WRITE);
  fs << "R" << cvm(p.R) << "T" << cvm(p.T);
  fs.release();
  EXPECT_LT(pose_difference_mm(pair + "," + ex, p), 1e-6);
}

TEST(RosCameraInfo, RefusalsNameFileAndField) {
  const PinholeStereo p = rig(false);
  const std::string spec = write_ros(p, "rosbad");
  const std::string left = spec.substr(0, spec.find(','));
  const std::string right = spec.substr(spec.find(',') + 1);
  const std::string good = read(left);
  auto swap_in = [&](const std::string &from, const std::string &to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    std::ofstream(left) << t;
  };
  swap_in("plumb_bob", "equidistant");
  expect_names(load_error(spec), left, "distortion_model", "equidistant");
  swap_in("rows: 3\n  cols: 3", "rows: 2\n  cols: 3");
  expect_names(load_error(spec), left, "camera_matrix", "rows x cols");
  swap_in("image_width: 1280", "image_width: wide");
  expect_names(load_error(spec), left, "image_width", "not a list of numbers");
  std::ofstream(left) << good;
  // The files swapped: the "right" one is left of the other.
  expect_names(load_error(right + "," + left), left, "projection_matrix",
               "give the left camera's file first");
  expect_names(load_error(left), left, "camera_matrix", "left.yaml,right.yaml");
  // A monocular camera_info as the right camera: no baseline.
  expect_names(load_error(left + "," + left), left, "projection_matrix",
               "no baseline");
}

// ------------------------------------------------------------ Kalibr
TEST(Kalibr, CamchainSamePosesAsThePinholeFile) {
  const PinholeStereo p = rig(false);
  const std::string path = write("camchain.yaml", kalibr_text(p));
  EXPECT_LT(pose_difference_mm(path, p), 1e-6);
  const auto m = load_stereo_calibration(path);
  EXPECT_EQ(m->image_width(), 1280);
  EXPECT_NEAR(dynamic_cast<const PinholeStereoModel &>(*m).params().T.norm(),
              300, 1e-9);
  // PyYAML's explicit document start.
  EXPECT_LT(pose_difference_mm(
                write("camchain_start.yaml", "---\n" + kalibr_text(p)), p),
            1e-6);
}

TEST(Kalibr, RefusalsNameFileAndField) {
  const PinholeStereo p = rig(false);
  const std::string good = kalibr_text(p);
  auto bad = [&](const std::string &from, const std::string &to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    return write("kalibr_bad.yaml", t);
  };
  const std::string mm = write("kalibr_mm.yaml", kalibr_text(p, 1.0));
  expect_names(load_error(mm), mm, "cam1.T_cn_cnm1", "looks like millimetres");
  std::ofstream(mm, std::ios::app) << "units: mm\n";
  EXPECT_LT(pose_difference_mm(mm, p), 1e-6);
  expect_names(load_error(bad("camera_model: pinhole", "camera_model: omni")),
               path_of("kalibr_bad.yaml"), "cam0.camera_model", "omni");
  expect_names(
      load_error(bad("distortion_model: radtan", "distortion_model: equi")),
      path_of("kalibr_bad.yaml"), "cam0.distortion_model", "equi");
  expect_names(load_error(bad("  - [0.0, 0.0, 0.0, 1.0]", "  - [0.0, 0.0]")),
               path_of("kalibr_bad.yaml"), "cam1.T_cn_cnm1",
               "expected 16 values");
  expect_names(load_error(bad("resolution: [1280", "resolution: [12.5")),
               path_of("kalibr_bad.yaml"), "cam0.resolution", "image size");
  expect_names(load_error(bad("cam1:", "camX:")), path_of("kalibr_bad.yaml"),
               "cam1", "missing");
}

// -------------------------------------------------- POSCOM's own file
TEST(PinholeUnits, MetresRefusedInPoscomFilesToo) {
  PinholeStereo p = rig();
  p.T /= 1000;
  cv::FileStorage fs(path_of("metres.yml"), cv::FileStorage::WRITE);
  fs << "image_width" << 1280 << "image_height" << 1024 << "K1" << cvm(p.left.K)
     << "D1" << cvm(p.left.D.transpose()) << "K2" << cvm(p.right.K) << "D2"
     << cvm(p.right.D.transpose()) << "R" << cvm(p.R) << "T" << cvm(p.T);
  fs.release();
  expect_names(load_error(path_of("metres.yml")), path_of("metres.yml"), "T",
               "looks like metres");
  append(path_of("metres.yml"), "units: m\n");
  EXPECT_NEAR(dynamic_cast<const PinholeStereoModel &>(
                  *load_stereo_calibration(path_of("metres.yml")))
                  .params()
                  .T.norm(),
              300, 1e-9);
}

// ----------------------------------------- 8, 12, 14 coefficients
TEST(Distortion, AllOpenCvCountsProjectAsOpenCvAndRoundTrip) {
  std::vector<double> all = {-0.21,  0.09,   0.0007, -0.0004, -0.015,
                             0.03,   -0.01,  0.004,  0.0012,  -0.0006,
                             0.0009, 0.0003, 0.01,   -0.008};
  for (int n : {4, 5, 8, 12, 14}) {
    PinholeCamera c;
    c.width = 1280;
    c.height = 1024;
    c.K << 1400, 0, 650, 0, 1390, 500, 0, 0, 1; // projectPoints has no skew
    ASSERT_TRUE(c.set_distortion_coefficients({all.begin(), all.begin() + n}));
    EXPECT_EQ(c.distortion_coefficients().size(), std::max(n, 5));
    std::vector<cv::Point3d> pts;
    for (double x = -0.45; x <= 0.45; x += 0.05)
      for (double y = -0.35; y <= 0.35; y += 0.05)
        pts.emplace_back(x * 1000, y * 1000, 1000);
    std::vector<cv::Point2d> cv_px;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cvm(c.K),
                      cvm(Eigen::VectorXd::Map(all.data(), n).transpose()),
                      cv_px);
    double worst_cv = 0, worst_trip = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3d X(pts[i].x, pts[i].y, pts[i].z);
      const Eigen::Vector2d px = *c.project(X);
      worst_cv = std::max(
          worst_cv, (px - Eigen::Vector2d(cv_px[i].x, cv_px[i].y)).norm());
      // Undistort and distort again: back on the measured pixel.
      const auto xn = c.pixel_to_normalized(px);
      ASSERT_TRUE(xn) << n << " coefficients, point " << i;
      const Eigen::Vector2d back = *c.project(xn->homogeneous());
      worst_trip = std::max(worst_trip, (back - px).norm());
      // And the ray is the point's.
      EXPECT_LT((*xn - X.head<2>() / X.z()).norm(), 1e-9);
    }
    // For comparison: cv::undistortPoints' fixed-point iteration, with its
    // default 5 iterations and with 100 (figures printed, not asserted).
    const cv::Mat D = cvm(Eigen::VectorXd::Map(all.data(), n).transpose());
    double worst_opencv[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      std::vector<cv::Point2d> xn_cv;
      if (k == 0)
        cv::undistortPoints(cv_px, xn_cv, cvm(c.K), D);
      else
        cv::undistortPoints(cv_px, xn_cv, cvm(c.K), D, cv::noArray(),
                            cv::noArray(),
                            cv::TermCriteria(cv::TermCriteria::COUNT, 100, 0));
      for (size_t i = 0; i < pts.size(); ++i) {
        const auto back = c.project({xn_cv[i].x, xn_cv[i].y, 1.0});
        worst_opencv[k] =
            std::max(worst_opencv[k],
                     (*back - Eigen::Vector2d(cv_px[i].x, cv_px[i].y)).norm());
      }
    }
    std::printf("%2d coefficients: |ours - cv::projectPoints| %.3g px, "
                "round trip %.3g px (cv::undistortPoints: %.3g px, with 100 "
                "iterations %.3g px)\n",
                n, worst_cv, worst_trip, worst_opencv[0], worst_opencv[1]);
    EXPECT_LT(worst_cv, 1e-9) << n;
    EXPECT_LT(worst_trip, 1e-6) << n;
  }
}

TEST(Distortion, FourteenCoefficientsThroughAPoscomFile) {
  PinholeStereo p = rig();
  p.right.D_more << 0.03, -0.01, 0.004, 0.0012, -0.0006, 0.0009, 0.0003, 0.01,
      -0.008;
  save_stereo_calibration(PinholeStereoModel(p), path_of("d14.yml"));
  const auto m = load_stereo_calibration(path_of("d14.yml"));
  const auto &q = dynamic_cast<const PinholeStereoModel &>(*m).params();
  EXPECT_EQ(q.right.distortion_coefficients().size(), 14);
  EXPECT_EQ(q.left.distortion_coefficients().size(), 8);
  EXPECT_EQ(q.right.D_more, p.right.D_more);
  EXPECT_LT(pose_difference_mm(path_of("d14.yml"), p), 1e-6);
}
