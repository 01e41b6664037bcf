// Round trip: a generated target PNG, read back, is the surface texture of
// a rendered card; the target is trained from a rectangle (it is in no
// catalog) and then detected with the trained catalog. Plus the tools'
// messages for bad input.
#include "gray_chart.h"
#include "poscom/core/error.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/response_file.h"
#include "poscom/train/gray_step_response.h"
#include "poscom/render/scene.h"
#include "poscom/train/brightness_training.h"
#include "poscom/train/print_raster.h"
#include "poscom/train/seed_locate.h"
#include "test_env.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <unistd.h>

using namespace poscom;

namespace {

std::string temp_path(const std::string &name) {
  return "/tmp/poscom-train-test-" + std::to_string(getpid()) + "-" + name;
}

// Run a tool, return its exit code and stderr.
int run_tool(const std::string &args, std::string *err) {
  const std::string e = temp_path("stderr.txt");
  const int rc = std::system(
      (test::build_dir() + "/tools/" + args + " > /dev/null 2> " + e).c_str());
  std::ifstream in(e);
  std::stringstream s;
  s << in.rdbuf();
  *err = s.str();
  std::remove(e.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Run a tool, return its exit code; its stdout in *out.
int run_tool_output(const std::string &args, std::string *out) {
  const std::string o = temp_path("stdout.txt");
  const int rc = std::system(
      (test::build_dir() + "/tools/" + args + " > " + o + " 2> /dev/null")
          .c_str());
  std::ifstream in(o);
  std::stringstream s;
  s << in.rdbuf();
  *out = s.str();
  std::remove(o.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// One textured card 0.9 m in front of the left camera, slightly turned.
Scene textured_scene(const cv::Mat &reflectance, double mm_per_px, double gain,
                     uint64_t seed) {
  Scene base = make_default_cell();
  Scene s;
  s.cameras = base.cameras;
  RenderTarget t = base.targets[4]; // a pose that faces the rig
  t.id = 21;
  t.texture = reflectance;
  t.texture_mm_per_px = mm_per_px;
  s.targets = {t};
  s.conditions.lighting_gain = gain;
  s.conditions.lighting_gradient = {0.15, -0.1};
  s.conditions.blur_sigma_px = 0.6;
  s.conditions.electrons_per_dn = 25;
  s.conditions.read_noise_dn = 1.0;
  s.conditions.supersampling = 4;
  s.conditions.seed = seed;
  return s;
}

} // namespace

TEST(RoundTrip, PrintedPngRenderedTrainedDetected) {
  CatalogEntry wanted;
  wanted.id = 21;
  wanted.ratio = 0.45;
  PrintOptions po;
  po.sheet = SheetSize::kFit;
  const PrinterResponse printer = PrinterResponse::thesis_default();
  const PrintDocument doc = layout_targets({wanted}, printer, po);
  const PlacedTarget &placed = doc.pages[0].targets[0];
  double mm_per_px = 0;
  const cv::Mat png =
      rasterize_card_texture(doc.pages[0], placed, 254.0, &mm_per_px);
  const std::string file = temp_path("target21.png");
  ASSERT_TRUE(cv::imwrite(file, png));
  const cv::Mat back = cv::imread(file, cv::IMREAD_GRAYSCALE);
  std::remove(file.c_str());
  ASSERT_EQ(back.size(), png.size());
  const cv::Mat refl = gray_to_reflectance(back, printer, 0.85);

  std::vector<TargetMeasurement> ms;
  for (int k = 0; k < 3; ++k) {
    const Scene s = textured_scene(refl, mm_per_px, 0.5 + 0.2 * k, 30 + k);
    const RenderedView rv = render_view(s, 0);
    ASSERT_TRUE(rv.truth[0].in_view);
    Eigen::Vector2d lo = rv.truth[0].vertices_px[0], hi = lo;
    for (const auto &p : rv.truth[0].vertices_px)
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const cv::Rect rect(int(lo.x()) - 15, int(lo.y()) - 15,
                        int(hi.x() - lo.x()) + 30, int(hi.y() - lo.y()) + 30);
    TargetMeasurement m;
    m.id = 21;
    m.camera = "left";
    m.probes = probe_target(rv.image, locate_target_in_rect(rv.image, rect, {}),
                            {}, &m.stats);
    EXPECT_EQ(m.stats.valid, 32);
    ms.push_back(m);
  }
  const Catalog trained = trained_catalog(summarize_pooled(ms, {}));
  ASSERT_EQ(trained.size(), 1u);
  const double truth = placed.printed_ratio; // whole gray level printed
  EXPECT_NEAR(trained.entries()[0].ratio, truth, 0.005);
  EXPECT_NEAR(truth, 0.45, 0.002);
  std::printf("printed gray %.0f, printed ratio %.5f, trained %.5f\n",
              placed.stripe_gray, truth, trained.entries()[0].ratio);

  const Detector det(trained);
  const RenderedView rv =
      render_view(textured_scene(refl, mm_per_px, 0.8, 77), 0);
  const auto found = det.detect(rv.image).targets;
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 21);
  EXPECT_LT((found[0].center_px - rv.truth[0].center_px).norm(), 0.5);
}

// The symmetry mark as printed (poscom-target's layout and PNG) is where the
// model has it: rendered as the card's texture at four in-plane turns, the
// detector reads it and labels the vertices as the truth's.
TEST(RoundTrip, PrintedMarkIsReadWhereTheModelHasIt) {
  CatalogEntry e;
  e.id = 21;
  e.ratio = 0.45;
  e.geometry.mark = e.geometry.default_mark();
  PrintOptions po;
  po.sheet = SheetSize::kFit;
  const PrinterResponse printer = PrinterResponse::thesis_default();
  const PrintDocument doc = layout_targets({e}, printer, po);
  const PlacedTarget &placed = doc.pages[0].targets[0];
  const auto mark =
      std::find_if(doc.pages[0].rects.begin(), doc.pages[0].rects.end(),
                   [](const PrintRect &r) { return r.role == "mark"; });
  ASSERT_NE(mark, doc.pages[0].rects.end());
  EXPECT_EQ(mark->gray, 0);
  // Page y runs down, target y up.
  EXPECT_NEAR(mark->x_mm + mark->w_mm / 2 - placed.origin_mm.x(), -44.45, 1e-9);
  EXPECT_NEAR(placed.origin_mm.y() - (mark->y_mm + mark->h_mm / 2), 44.45,
              1e-9);
  double mm_per_px = 0;
  const cv::Mat refl = gray_to_reflectance(
      rasterize_card_texture(doc.pages[0], placed, 254.0, &mm_per_px), printer,
      0.85);
  CatalogEntry known = e;
  known.ratio = placed.printed_ratio;
  const Detector det(Catalog({known}, "printed"));
  for (int turn = 0; turn < 4; ++turn) {
    Scene s = textured_scene(refl, mm_per_px, 0.8, 90 + turn);
    s.targets[0].T_world_target.rotate(
        Eigen::AngleAxisd(turn * M_PI / 2 + 0.3, Eigen::Vector3d::UnitZ()));
    const RenderedView rv = render_view(s, 0);
    const auto found = det.detect(rv.image).targets;
    ASSERT_EQ(found.size(), 1u) << "turn " << turn;
    EXPECT_EQ(found[0].mark, MarkState::kFound) << "turn " << turn;
    double same = 0, turned = 0;
    for (int i = 0; i < 8; ++i) {
      same += (found[0].vertices_px[i] - rv.truth[0].vertices_px[i]).norm();
      turned += (found[0].vertices_px[TargetGeometry::kHalfTurn[i]] -
                 rv.truth[0].vertices_px[i])
                    .norm();
    }
    EXPECT_LT(same, turned) << "turn " << turn;
  }
}

// The camera's response measured once from a printed gray-step chart,
// written by poscom-train and read by poscom-detect: a video-mode camera's
// targets are named right from the first frame, with no estimate needed.
TEST(RoundTrip, GrayStepChartGivesAResponseFileTheDetectorReads) {
  const double gamma = 0.45, black = 9;
  // The renderer's white is 255 DN: the chart's span is 255 - black.
  const test::SeenChart c = test::seen_gray_chart(gamma, black, 246, 1.0, 5);
  const std::string chart = temp_path("chart.png"),
                    response = temp_path("response.json");
  ASSERT_TRUE(cv::imwrite(chart, c.image));
  std::string out;
  const std::string rect =
      std::to_string(c.steps.x) + "," + std::to_string(c.steps.y) + "," +
      std::to_string(c.steps.width) + "," + std::to_string(c.steps.height);
  ASSERT_EQ(run_tool_output("poscom-train --camera cam1 --steps-rect " + rect +
                                " " + chart + " --response-out " + response,
                            &out),
            0);
  std::remove(chart.c_str());
  const ResponseFile f = load_response_file(response);
  // The file holds the fit of the chart exactly.
  std::vector<double> rho;
  for (double g : c.grays)
    rho.push_back(PrinterResponse::thesis_default().ratio_for_gray(g));
  const GrayStepFit fit =
      fit_gray_steps(rho, measure_gray_steps(c.image, c.steps, 9));
  EXPECT_EQ(f.response.gamma, fit.response.gamma);
  EXPECT_EQ(f.response.black_level_dn, fit.response.black_level_dn);
  EXPECT_EQ(f.response.white_level_dn, fit.response.white_level_dn);
  std::printf("chart fit: gamma %.4f black %.2f DN white %.2f DN\n",
              f.response.gamma, f.response.black_level_dn,
              f.response.white_level_dn);
  EXPECT_NEAR(f.response.gamma, gamma, 0.02);
  EXPECT_NEAR(f.response.black_level_dn, black, 3.0);
  EXPECT_EQ(f.camera, "cam1");
  EXPECT_EQ(f.fit_steps.value_or(0), 9);

  Scene scene = make_default_cell();
  scene.conditions.gamma = gamma;
  scene.conditions.black_level = black;
  const RenderedView rv = render_view(scene, 0);
  const std::string cell = temp_path("cell.png");
  ASSERT_TRUE(cv::imwrite(cell, rv.image));
  // ids named with the file, and with a linear camera assumed.
  auto named = [&](const std::string &opts, int *wrong) {
    std::string line;
    EXPECT_EQ(run_tool_output("poscom-detect " + opts + " " + cell, &line), 0);
    const nlohmann::json j = nlohmann::json::parse(line);
    int right = 0;
    *wrong = 0;
    for (const auto &t : j.at("targets")) {
      const Eigen::Vector2d at(t.at("center_px")[0], t.at("center_px")[1]);
      for (const auto &truth : rv.truth)
        if (truth.in_view && (truth.center_px - at).norm() < 2)
          (truth.id == t.at("id").get<int>() ? right : *wrong) += 1;
    }
    return right;
  };
  int wrong = 0, wrong_linear = 0;
  const int right = named("--response-file " + response, &wrong);
  const int right_linear = named("--gamma 1", &wrong_linear);
  std::printf("response file: %d named right, %d wrong; assumed linear: %d "
              "right, %d wrong\n",
              right, wrong, right_linear, wrong_linear);
  int in_view = 0;
  for (const auto &t : rv.truth)
    in_view += t.in_view;
  EXPECT_EQ(right, in_view);
  EXPECT_EQ(wrong, 0);
  std::remove(cell.c_str());
  std::remove(response.c_str());
}

TEST(Tools, BadInputGivesClearMessages) {
  std::string err;
  EXPECT_EQ(run_tool("poscom-train --id 1 /nonexistent/a.png", &err), 1);
  EXPECT_NE(err.find("/nonexistent/a.png"), std::string::npos) << err;

  // An image without any target.
  const std::string blank = temp_path("blank.png");
  cv::imwrite(blank, cv::Mat(300, 400, CV_8UC1, cv::Scalar(128)));
  EXPECT_EQ(run_tool("poscom-train --id 1 " + blank, &err), 1);
  EXPECT_NE(err.find("no target found"), std::string::npos) << err;
  EXPECT_EQ(run_tool("poscom-train --id 1 --seed 200,150 " + blank, &err), 1);
  EXPECT_NE(err.find("seed (200.0, 150.0): not on a target stripe"),
            std::string::npos)
      << err;
  std::remove(blank.c_str());

  // A catalog whose ranges overlap.
  const std::string cat = temp_path("overlap.json");
  std::ofstream(cat) << R"({"poscom_catalog": 1, "targets": [
    {"id": 1, "ratio": 0.30, "tolerance": 0.05},
    {"id": 2, "ratio": 0.36, "tolerance": 0.05}]})";
  EXPECT_EQ(run_tool("poscom-train --label-with " + cat + " x.png", &err), 1);
  EXPECT_NE(err.find("overlaps id 1"), std::string::npos) << err;
  EXPECT_EQ(
      run_tool("poscom-target --catalog " + cat + " --pdf /tmp/x.pdf", &err),
      1);
  EXPECT_NE(err.find("overlaps id 1"), std::string::npos) << err;
  std::remove(cat.c_str());

  EXPECT_EQ(run_tool("poscom-choose --table /nonexistent.csv", &err), 1);
  EXPECT_NE(err.find("/nonexistent.csv: cannot open"), std::string::npos)
      << err;
}
