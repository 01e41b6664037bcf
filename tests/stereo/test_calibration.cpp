// Calibration of both models from synthetic correspondences: accuracy on
// the numbers the brief asks for, and refusal of bad input.
#include "calib_fixtures.h"
#include "poscom/core/error.h"
#include "poscom/stereo/dlt_calibration.h"
#include "poscom/stereo/pinhole_calibration.h"

#include <cstdio>
#include <gtest/gtest.h>

using namespace poscom;

namespace {

constexpr double kNoisePx = 0.05;

// The brief's setup: a 1 m cube at 1-2 m stand-off, k1 = -0.15, seen by two
// 1280x1024 cameras, f = 1500 px, baseline 300 mm (the default cell's rig).
// Of 140 points drawn in the cube about 130 are seen by both cameras.
PinholeStereoModel cube_rig(double k1 = -0.15) {
  return PinholeStereoModel(test::make_rig(300, 1500, 1280, 1024, k1, 1500));
}

std::vector<Eigen::Vector3d> cube(int n, uint32_t seed) {
  return test::box_points(n, {-500, -500, 1000}, {500, 500, 2000}, seed);
}

struct HeldOut {
  double rms_mm = 0;       // noise-free pixels: the calibration's own error
  double noisy_rms_mm = 0; // pixels with the calibration noise
};

HeldOut held_out_error(const StereoModel &m, const PinholeStereoModel &rig,
                       const std::vector<Eigen::Vector3d> &pts) {
  HeldOut h;
  const auto exact = test::project_points(rig, pts, 0.0, 1);
  const auto noisy = test::project_points(rig, pts, kNoisePx, 2);
  double ss = 0, ssn = 0;
  for (size_t i = 0; i < exact.size(); ++i) {
    const auto t = m.triangulate(exact[i].px[0], exact[i].px[1]);
    const auto tn = m.triangulate(noisy[i].px[0], noisy[i].px[1]);
    EXPECT_TRUE(t && tn);
    if (!t || !tn)
      continue;
    ss += (t->point_mm - exact[i].world_mm).squaredNorm();
    ssn += (tn->point_mm - exact[i].world_mm).squaredNorm();
  }
  h.rms_mm = std::sqrt(ss / double(exact.size()));
  h.noisy_rms_mm = std::sqrt(ssn / double(exact.size()));
  return h;
}

CalibrationOptions options(const StereoModel &rig, int order = 3) {
  CalibrationOptions o;
  o.image_width = rig.image_width();
  o.image_height = rig.image_height();
  o.lens_order = order;
  return o;
}

struct DltRun {
  double rms_coord_px[2];
  HeldOut at_1m, cube;
  double predicted_mm;
};

DltRun run_dlt(int order, uint32_t seed, bool print = true,
               DltLens lens = DltLens::kPolynomial) {
  const PinholeStereoModel rig = cube_rig();
  const auto data =
      test::project_points(rig, cube(140, seed), kNoisePx, seed + 1);
  EXPECT_GE(data.size(), 100u);
  CalibrationOptions o = options(rig, order);
  o.dlt_lens = lens;
  const DltCalibration cal = calibrate_dlt(data, o);
  const DltStereoModel model(cal.params);
  DltRun r;
  for (int v = 0; v < 2; ++v)
    r.rms_coord_px[v] = cal.report.cameras[v].rms_coord_px;
  // Held out: points at 1 m stand-off, and the whole cube.
  r.at_1m = held_out_error(
      model, rig,
      test::box_points(200, {-300, -300, 950}, {300, 300, 1050}, seed + 2));
  r.cube = held_out_error(model, rig, cube(200, seed + 3));
  r.predicted_mm = cal.report.predicted_rms_mm;
  if (print)
    std::printf(
        "dlt %s order %d seed %u, %zu points: rms per coordinate %.4f / "
        "%.4f px (staged %.4f / %.4f px vector); held-out at 1 m "
        "%.4f mm (noisy pixels %.4f), whole cube %.4f mm; predicted "
        "%.4f mm\n",
        to_string(lens), order, seed, data.size(), r.rms_coord_px[0],
        r.rms_coord_px[1], cal.report.cameras[0].staged_rms_px,
        cal.report.cameras[1].staged_rms_px, r.at_1m.rms_mm,
        r.at_1m.noisy_rms_mm, r.cube.rms_mm, r.predicted_mm);
  return r;
}

} // namespace

// Order 5 (the thesis formula's general order): the brief's figures.
TEST(DltCalibration, CubeOrder5MeetsNoiseAndHeldOut) {
  double ss = 0;
  const uint32_t seeds[] = {21, 321, 521};
  for (uint32_t seed : seeds) {
    const DltRun r = run_dlt(5, seed);
    for (double rms : r.rms_coord_px)
      EXPECT_LE(rms, 1.2 * kNoisePx);
    ss += r.at_1m.rms_mm * r.at_1m.rms_mm;
  }
  const double rms = std::sqrt(ss / 3);
  std::printf("order 5 held-out RMS at 1 m over 3 seeds: %.4f mm\n", rms);
  EXPECT_LE(rms, 0.15);
}

// The thesis's cubic cannot follow k1 = -0.15 over the whole field (its
// inverse needs r^4 terms): a measured miss of the brief's figures, asserted
// at what it reaches so that a regression still shows.
TEST(DltCalibration, CubeOrder3ThesisCubic) {
  double ss = 0;
  for (uint32_t seed : {21u, 321u, 521u}) {
    const DltRun r = run_dlt(3, seed);
    for (double rms : r.rms_coord_px)
      EXPECT_LE(rms, 0.085);
    ss += r.at_1m.rms_mm * r.at_1m.rms_mm;
  }
  const double rms = std::sqrt(ss / 3);
  std::printf("order 3 held-out RMS at 1 m over 3 seeds: %.4f mm\n", rms);
  EXPECT_LE(rms, 0.22);
}

// The Brown lens (16 parameters per camera instead of order 5's 47) has the
// form of the rig's lens: at the noise like order 5 and closer held out
// (measured 0.086 mm over the 3 seeds, order 5 0.107 mm), in 1 % of the
// time.
TEST(DltCalibration, CubeBrownLens) {
  double ss = 0;
  for (uint32_t seed : {21u, 321u, 521u}) {
    const DltRun r = run_dlt(3, seed, true, DltLens::kBrown);
    for (double rms : r.rms_coord_px)
      EXPECT_LE(rms, 1.2 * kNoisePx);
    ss += r.at_1m.rms_mm * r.at_1m.rms_mm;
  }
  const double rms = std::sqrt(ss / 3);
  std::printf("brown lens held-out RMS at 1 m over 3 seeds: %.4f mm\n", rms);
  EXPECT_LE(rms, 0.10);
}

// Without distortion the cubic is exact up to noise.
TEST(DltCalibration, NoDistortionCubicAtNoiseLevel) {
  const PinholeStereoModel rig = cube_rig(0.0);
  const auto data = test::project_points(rig, cube(140, 7), kNoisePx, 8);
  const DltCalibration cal = calibrate_dlt(data, options(rig, 3));
  for (const auto &c : cal.report.cameras) {
    EXPECT_LE(c.rms_coord_px, 1.2 * kNoisePx);
    EXPECT_EQ(int(c.param_stddev.size()), 25);
    EXPECT_TRUE(c.param_stddev.allFinite());
  }
  EXPECT_GT(cal.report.predicted_rms_mm, 0.0);
  EXPECT_LT(cal.report.predicted_rms_mm, 0.5);
}

TEST(DltCalibration, ReportsOutlier) {
  const PinholeStereoModel rig = cube_rig();
  auto data = test::project_points(rig, cube(140, 9), kNoisePx, 10);
  data[17].px[1] += Eigen::Vector2d(3, -2);
  const DltCalibration cal = calibrate_dlt(data, options(rig, 5));
  EXPECT_EQ(cal.report.cameras[1].worst_index, 17);
  ASSERT_FALSE(cal.report.cameras[1].outliers.empty());
  EXPECT_EQ(cal.report.cameras[1].outliers[0], 17);
  EXPECT_TRUE(cal.report.cameras[0].outliers.empty() ||
              cal.report.cameras[0].outliers.size() <= 2);
}

TEST(PinholeCalibration, CubeWithOpenCv) {
  const PinholeStereoModel rig = cube_rig();
  const auto data = test::project_points(rig, cube(140, 31), kNoisePx, 32);
  const PinholeCalibration cal = calibrate_pinhole(data, options(rig));
  ASSERT_TRUE(cal.params.world_from_left);
  // World of the data is the true left camera: world_from_left ~ identity.
  EXPECT_LT(cal.params.world_from_left->translation().norm(), 1.0);
  const PinholeStereoModel model(cal.params);
  double ss = 0;
  int n = 0;
  for (const auto &X :
       test::box_points(200, {-300, -300, 950}, {300, 300, 1050}, 33)) {
    const auto t = model.triangulate(*rig.project(0, X), *rig.project(1, X));
    ASSERT_TRUE(t);
    const Eigen::Vector3d Xw = *cal.params.world_from_left * t->point_mm;
    ss += (Xw - X).squaredNorm();
    ++n;
  }
  const double held = std::sqrt(ss / n);
  std::printf("pinhole: rms per coordinate %.4f / %.4f px, held-out at 1 m "
              "%.4f mm, predicted %.4f mm, fx %.2f (true 1500)\n",
              cal.report.cameras[0].rms_coord_px,
              cal.report.cameras[1].rms_coord_px, held,
              cal.report.predicted_rms_mm, cal.params.left.K(0, 0));
  for (const auto &c : cal.report.cameras)
    EXPECT_LE(c.rms_coord_px, 1.2 * kNoisePx);
  EXPECT_LE(held, 0.15);
  EXPECT_NEAR(cal.params.left.D[0], -0.15, 0.01);
}

TEST(Calibration, BadInputIsRefusedWithAReason) {
  const PinholeStereoModel rig = cube_rig();
  const auto good = test::project_points(rig, cube(60, 41), kNoisePx, 42);
  const auto expect_error = [&](std::vector<Correspondence> d,
                                CalibrationOptions o, const std::string &what) {
    try {
      calibrate_dlt(d, o, "calib.csv");
      ADD_FAILURE() << "no error, expected " << what;
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos)
          << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("calib.csv", 0), 0u) << e.what();
    }
  };
  expect_error({good.begin(), good.begin() + 8}, options(rig), "need at least");
  auto flat = good;
  for (auto &c : flat)
    c.world_mm.z() = 1200;
  expect_error(flat, options(rig), "coplanar");
  auto nan = good;
  nan[3].px[0].x() = NAN;
  expect_error(nan, options(rig), "not finite");
  CalibrationOptions small = options(rig);
  small.image_width = 640;
  small.image_height = 480;
  expect_error(good, small, "mismatched image size");
  EXPECT_THROW(calibrate_pinhole(flat, options(rig), "calib.csv"), Error);
}

TEST(Correspondences, CsvRoundTripAndErrors) {
  const PinholeStereoModel rig = cube_rig();
  auto data = test::project_points(rig, cube(20, 51), kNoisePx, 52);
  data[0].frame = 3;
  data[0].id = 4;
  data[0].vertex = 5;
  const auto back =
      parse_correspondences_csv(correspondences_csv(data), "x.csv");
  ASSERT_EQ(back.size(), data.size());
  EXPECT_LT((back[7].px[1] - data[7].px[1]).norm(), 1e-6);
  EXPECT_EQ(back[0].vertex, 5);
  // Columns in another order, extra columns, comments.
  const auto c = parse_correspondences_csv(
      "# measured\nf1,g1,f2,g2,x,y,z,note\n1,2,3,4,5,6,7,8\n", "y.csv");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].world_mm.z(), 7);
  EXPECT_EQ(c[0].px[1].x(), 3);
  try {
    parse_correspondences_csv("x,y,z,f1,g1,f2\n", "z.csv");
    ADD_FAILURE();
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("z.csv: line 1: header: column 'g2'"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parse_correspondences_csv("x,y,z,f1,g1,f2,g2\n1,2,3,4,5,6,abc\n",
                                         "w.csv"),
               Error);
  EXPECT_THROW(load_correspondences_csv("/nonexistent.csv"), Error);
}
