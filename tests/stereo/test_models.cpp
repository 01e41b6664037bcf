// Camera models: OpenCV stereo YAML against cv::triangulatePoints, the thesis
// coefficient file round trip, triangulation accuracy and failure cases.
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_model.h"
#include "poscom/stereo/pinhole_model.h"
#include "stereo_fixtures.h"

#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <unistd.h>

using namespace poscom;

namespace {

std::string tmp_path(const std::string &name) {
  return "/tmp/poscom_stereo_" + std::to_string(getpid()) + "_" + name;
}

cv::Mat cvm(const Eigen::MatrixXd &m) {
  cv::Mat o(int(m.rows()), int(m.cols()), CV_64F);
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c)
      o.at<double>(r, c) = m(r, c);
  return o;
}

// A file as an OpenCV tool writes it: no `model`, stereoCalibrate's keys.
std::string write_opencv_yaml(const PinholeStereo &p) {
  const std::string path = tmp_path("opencv.yml");
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  fs << "image_width" << p.left.width << "image_height" << p.left.height;
  fs << "K1" << cvm(p.left.K) << "D1" << cvm(p.left.D.transpose());
  fs << "K2" << cvm(p.right.K) << "D2" << cvm(p.right.D.transpose());
  fs << "R" << cvm(p.R) << "T" << cvm(p.T);
  fs.release();
  return path;
}

// A DLT stereo pair equal to an undistorted pinhole rig, with a non-trivial
// correction polynomial and normalisations.
DltStereo dlt_from_rig(const PinholeStereoModel &rig) {
  DltStereo d;
  d.image_width = rig.image_width();
  d.image_height = rig.image_height();
  d.world_offset_mm = {10, -20, 1000};
  d.world_scale_mm = {250, 200, 300};
  for (int v = 0; v < 2; ++v) {
    DltCamera &c = d.cam[v];
    c.pixel_offset_px = {640, 512};
    c.pixel_scale_px = {640, 512};
    const Eigen::Matrix3d Ninv = c.pixel_denormalisation().inverse();
    const Eigen::Matrix<double, 3, 4> A =
        Ninv * rig.projection_matrix(v) * d.world_normalisation().inverse();
    c.a = dlt_parameters(A);
    c.df = {1e-4, 2e-3, -1e-3, 1e-3, 5e-4, -2e-4, -0.02, 1e-3, -0.018, 2e-4};
    c.dg = {-2e-4, 1e-3, 1e-3, -5e-4, 1e-3, 2e-4, 1e-3, -0.019, 2e-4, -0.021};
  }
  return d;
}

} // namespace

TEST(PinholeModel, OpenCvYamlTriangulatesLikeCvTriangulatePoints) {
  const PinholeStereo rig = test::make_rig(300, 1500, 1280, 1024, -0.15);
  const std::string path = write_opencv_yaml(rig);
  const auto model = load_stereo_calibration(path);
  std::remove(path.c_str());
  ASSERT_EQ(model->model_name(), "pinhole");
  EXPECT_EQ(model->reference_frame(), "left-camera");
  EXPECT_EQ(model->image_width(), 1280);

  // Noisy pixels, undistorted once; both triangulators get the same input.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.3);
  const auto pts =
      test::box_points(200, {-300, -250, 700}, {300, 250, 1400}, 3);
  cv::Mat x0(2, int(pts.size()), CV_64F), x1(2, int(pts.size()), CV_64F);
  std::vector<Eigen::Vector2d> u0, u1;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d a =
        *model->project(0, pts[i]) + Eigen::Vector2d(noise(rng), noise(rng));
    const Eigen::Vector2d b =
        *model->project(1, pts[i]) + Eigen::Vector2d(noise(rng), noise(rng));
    u0.push_back(*model->undistort(0, a));
    u1.push_back(*model->undistort(1, b));
    x0.at<double>(0, int(i)) = u0.back().x();
    x0.at<double>(1, int(i)) = u0.back().y();
    x1.at<double>(0, int(i)) = u1.back().x();
    x1.at<double>(1, int(i)) = u1.back().y();
  }
  cv::Mat X4;
  cv::triangulatePoints(cvm(model->projection_matrix(0)),
                        cvm(model->projection_matrix(1)), x0, x1, X4);
  double worst = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto X = model->triangulate_linear_ideal(u0[i], u1[i]);
    ASSERT_TRUE(X);
    const int c = int(i);
    const Eigen::Vector3d Xcv(X4.at<double>(0, c) / X4.at<double>(3, c),
                              X4.at<double>(1, c) / X4.at<double>(3, c),
                              X4.at<double>(2, c) / X4.at<double>(3, c));
    worst = std::max(worst, (*X - Xcv).norm());
  }
  std::printf("linear stage vs cv::triangulatePoints: worst %.3g mm\n", worst);
  EXPECT_LE(worst, 1e-6);
}

TEST(PinholeModel, TriangulatesDistortedPixelsExactly) {
  const PinholeStereoModel model(test::make_rig(300, 1500, 1280, 1024, -0.2));
  double worst = 0;
  for (const auto &X :
       test::box_points(300, {-400, -300, 600}, {400, 300, 1600}, 5)) {
    const auto t =
        model.triangulate(*model.project(0, X), *model.project(1, X));
    ASSERT_TRUE(t);
    worst = std::max(worst, (t->point_mm - X).norm());
    EXPECT_LT(t->reprojection_px, 1e-6);
    EXPECT_GT(t->parallax_deg, 5);
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(PinholeModel, IllConditionedGivesNullopt) {
  const PinholeStereoModel model(test::make_rig());
  // A point 200 m away: rays almost parallel.
  const Eigen::Vector3d far(100, 0, 200000);
  EXPECT_FALSE(
      model.triangulate(*model.project(0, far), *model.project(1, far)));
  // Pixels whose rays cross behind the cameras.
  EXPECT_FALSE(model.triangulate({200, 512}, {1100, 512}));
  EXPECT_FALSE(model.triangulate({NAN, 1}, {1, 1}));
}

TEST(PinholeModel, EpipolarDistance) {
  const PinholeStereoModel model(test::make_rig(300, 1500, 1280, 1024, -0.1));
  const Eigen::Vector3d X(50, 80, 1100);
  const Eigen::Vector2d a = *model.project(0, X), b = *model.project(1, X);
  EXPECT_LT(model.epipolar_distance_px(a, b), 1e-6);
  EXPECT_NEAR(model.epipolar_distance_px(a, b + Eigen::Vector2d(0, 2)), 2.0,
              0.1);
}

TEST(PinholeModel, YamlRoundTripWithWorldFromLeft) {
  PinholeStereo rig = test::make_rig(250, 1200, 1024, 768, -0.12);
  Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
  W.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())
                   .toRotationMatrix();
  W.translation() = Eigen::Vector3d(100, -50, 2000);
  rig.world_from_left = W;
  for (const char *ext : {"yml", "json"}) {
    const std::string path = tmp_path(std::string("rt.") + ext);
    save_stereo_calibration(PinholeStereoModel(rig), path);
    const auto m = load_stereo_calibration(path);
    std::remove(path.c_str());
    ASSERT_TRUE(m->world_from_left());
    EXPECT_LT((m->world_from_left()->matrix() - W.matrix()).norm(), 1e-9);
    const Eigen::Vector3d X(10, 20, 900);
    EXPECT_LT(
        (*m->project(1, X) - *PinholeStereoModel(rig).project(1, X)).norm(),
        1e-9);
  }
}

TEST(DltModel, MatchesTheRigItWasBuiltFrom) {
  const PinholeStereoModel rig(test::make_rig());
  DltStereo d = dlt_from_rig(rig);
  for (auto &c : d.cam)
    c.set_order(3);
  const DltStereoModel dlt(d);
  for (const auto &X :
       test::box_points(50, {-300, -200, 700}, {300, 200, 1300}, 9))
    for (int v = 0; v < 2; ++v)
      EXPECT_LT((*dlt.project(v, X) - *rig.project(v, X)).norm(), 1e-8);
  // The decomposed left camera is the rig's left camera (identity here).
  EXPECT_LT(
      (dlt.reference_from_left().matrix() - Eigen::Matrix4d::Identity()).norm(),
      1e-6);
}

TEST(DltModel, ThesisFileImportReproducesItsProjections) {
  const PinholeStereoModel rig(test::make_rig());
  DltStereo d = dlt_from_rig(rig);
  d.points = 96;
  d.rms_px = {0.05, 0.06};
  const DltStereoModel original(d);
  const std::string path = tmp_path("cmmcoefs.txt");
  save_stereo_calibration(original, path);
  const auto imported = load_stereo_calibration(path);
  std::remove(path.c_str());
  ASSERT_EQ(imported->model_name(), "dlt");
  EXPECT_EQ(imported->reference_frame(), "world");
  EXPECT_EQ(imported->image_width(), 1280);
  double worst_px = 0, worst_mm = 0, worst_corr = 0;
  for (const auto &X :
       test::box_points(100, {-300, -200, 700}, {300, 200, 1300}, 11)) {
    const Eigen::Vector2d a = *original.project(0, X),
                          b = *original.project(1, X);
    worst_px = std::max(worst_px, (*imported->project(0, X) - a).norm());
    worst_px = std::max(worst_px, (*imported->project(1, X) - b).norm());
    worst_corr = std::max(worst_corr, (a - *rig.project(0, X)).norm());
    const auto t = imported->triangulate(a, b);
    ASSERT_TRUE(t);
    worst_mm = std::max(worst_mm, (t->point_mm - X).norm());
  }
  EXPECT_LT(worst_px, 1e-9);
  EXPECT_LT(worst_mm, 1e-6);
  // The correction really is applied: pixels move away from the bare DLT.
  EXPECT_GT(worst_corr, 1.0);
}

// A pinhole camera is a DLT with a Brown lens about its principal point:
// the model reproduces the rig's distorted projections, and a .yml/.json
// file round trip keeps them; the thesis's .txt layout cannot hold it.
TEST(DltModel, BrownLensIsThePinholeCamera) {
  const PinholeStereo p = test::make_rig(300, 1500, 1280, 1024, -0.15);
  const PinholeStereoModel rig(p);
  DltStereo d = dlt_from_rig(rig);
  for (int v = 0; v < 2; ++v) {
    const PinholeCamera &k = v ? p.right : p.left;
    DltCamera &c = d.cam[v];
    c.lens = DltLens::kBrown;
    c.pixel_offset_px = {k.K(0, 2), k.K(1, 2)};
    c.pixel_scale_px = {k.K(0, 0), k.K(1, 1)};
    c.a = dlt_parameters(c.pixel_denormalisation().inverse() *
                         rig.projection_matrix(v) *
                         d.world_normalisation().inverse());
    for (int j = 0; j < 5; ++j)
      c.k[j] = k.D[j];
  }
  const DltStereoModel dlt(d);
  for (const char *ext : {"yml", "json"}) {
    const std::string path = tmp_path(std::string("brown.") + ext);
    save_stereo_calibration(dlt, path);
    const auto loaded = load_stereo_calibration(path);
    std::remove(path.c_str());
    double worst = 0, worst_mm = 0;
    for (const auto &X :
         test::box_points(50, {-300, -200, 700}, {300, 200, 1300}, 9))
      for (int v = 0; v < 2; ++v) {
        const Eigen::Vector2d px = *rig.project(v, X);
        worst = std::max(worst, (*dlt.project(v, X) - px).norm());
        worst = std::max(worst, (*loaded->project(v, X) - px).norm());
        // undistort() is the inverse: a pixel and its ideal one.
        worst = std::max(
            worst,
            (*loaded->distort(v, *loaded->undistort(v, px)) - px).norm());
        const auto t =
            loaded->triangulate(*rig.project(0, X), *rig.project(1, X));
        ASSERT_TRUE(t);
        worst_mm = std::max(worst_mm, (t->point_mm - X).norm());
      }
    EXPECT_LT(worst, 1e-8) << ext;
    EXPECT_LT(worst_mm, 1e-6) << ext;
  }
  EXPECT_THROW(save_stereo_calibration(dlt, tmp_path("brown.txt")), Error);
}

TEST(DltModel, UsesCameraTwoDenominators) {
  // Appendix C's slip (camera 1's a8..a10 in camera 2's rows) would
  // triangulate a rig with different denominators wrongly.
  const PinholeStereoModel rig(test::make_rig(400, 1500, 1280, 1024, 0, 700));
  const DltStereoModel dlt(dlt_from_rig(rig));
  EXPECT_GT(std::abs(dlt.params().cam[0].a[8] - dlt.params().cam[1].a[8]),
            1e-3);
  const Eigen::Vector3d X(40, -30, 800);
  const auto t = dlt.triangulate(*dlt.project(0, X), *dlt.project(1, X));
  ASSERT_TRUE(t);
  EXPECT_LT((t->point_mm - X).norm(), 1e-6);
}

TEST(CalibrationFiles, BadInputNamesFileAndField) {
  const auto expect_error = [](const std::string &path,
                               const std::string &what) {
    try {
      load_stereo_calibration(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos)
          << e.what();
    }
  };
  expect_error("/nonexistent/calib.yml", "cannot read");
  expect_error(tmp_path("x.ini"), "extension");
  const auto write = [](const std::string &name, const std::string &text) {
    const std::string p = tmp_path(name);
    std::ofstream(p) << text;
    return p;
  };
  const std::string base = "%YAML:1.0\nmodel: pinhole\nimage_width: 640\n"
                           "image_height: 480\n";
  std::string p = write("nok.yml", base);
  expect_error(p, "K1: missing");
  p = write("badmodel.yml", "%YAML:1.0\nmodel: fisheye\n");
  expect_error(p, "model: 'fisheye'");
  p = write("short.txt", "1 2 3\n");
  expect_error(p, "row 0");
  p = write("nan.txt", std::string(200, ' ') + "nan");
  expect_error(p, "not a finite number");
  // A pinhole file with a NaN in K1.
  const PinholeStereo rig = test::make_rig();
  PinholeStereo bad = rig;
  bad.left.K(0, 0) = NAN;
  EXPECT_THROW(PinholeStereoModel{bad}, Error);
  bad = rig;
  bad.right.width = 100;
  EXPECT_THROW(PinholeStereoModel{bad}, Error);
}
