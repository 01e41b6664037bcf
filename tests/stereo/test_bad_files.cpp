// Bad files for every parser: truncated, wrong types, NaN/inf, huge numbers,
// duplicate ids, non-invertible matrices, image sizes that do not match.
// Each must throw poscom::Error whose message names the file, the field and
// the problem; nothing else may escape (cv::Exception, json::exception).
#include "error_of.h"
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/stereo/collect.h"
#include "poscom/stereo/correspondences.h"
#include "poscom/stereo/dlt_model.h"
#include "poscom/stereo/pinhole_model.h"
#include "poscom/stereo/stereo_model.h"
#include "poscom/stereo/world_map.h"
#include "stereo_fixtures.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sys/stat.h>

using namespace poscom;
using poscom::test::error_of;

namespace {

const std::string kDir = "/tmp/poscom_bad_files";

std::string write(const std::string &name, const std::string &text) {
  mkdir(kDir.c_str(), 0755);
  const std::string path = kDir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string replace(std::string s, const std::string &from,
                    const std::string &to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture text lacks " << from;
  if (at != std::string::npos)
    s.replace(at, from.size(), to);
  return s;
}

void expect_message(const std::string &msg, const std::string &file,
                    const std::string &field, const std::string &problem) {
  EXPECT_NE(msg.find(file), std::string::npos) << msg;
  EXPECT_NE(msg.find(field), std::string::npos) << msg;
  EXPECT_NE(msg.find(problem), std::string::npos) << msg;
}

std::string calib_error(const std::string &name, const std::string &text) {
  const std::string path = write(name, text);
  return error_of([&] { load_stereo_calibration(path); });
}

// ---------------------------------------------------------------- pinhole
std::string pinhole_text(const std::string &ext) {
  const std::string path = kDir + "/good_pinhole" + ext;
  mkdir(kDir.c_str(), 0755);
  save_stereo_calibration(PinholeStereoModel(test::make_rig()), path);
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(BadPinhole, GoodFileLoadsAndChecksImageSize) {
  const auto m = load_stereo_calibration(write("p.yml", pinhole_text(".yml")));
  EXPECT_EQ(m->image_width(), 1280);
  EXPECT_NO_THROW(m->check_image_size(1280, 1024, "stream"));
  expect_message(error_of([&] { m->check_image_size(640, 480, "stream"); }),
                 "p.yml", "image_width",
                 "calibrated for 1280x1024, stream is 640x480");
}

TEST(BadPinhole, TruncatedYamlAndJson) {
  for (const std::string ext : {".yml", ".json"}) {
    const std::string t = pinhole_text(ext);
    for (size_t cut : {size_t(5), t.size() / 3, t.size() / 2, t.size() - 9}) {
      const std::string name = "trunc" + std::to_string(cut) + ext;
      const std::string msg = calib_error(name, t.substr(0, cut));
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
    }
  }
}

TEST(BadPinhole, MalformedYamlIsPoscomError) {
  expect_message(calib_error("bad.yml", "%YAML:1.0\n---\nK1: [1, 2\n  : }"),
                 "bad.yml", "", "FileStorage");
  expect_message(calib_error("bad.json", "{\"K1\": [1, 2,, }"), "bad.json", "",
                 "FileStorage");
}

// OpenCV chooses its parser by the first bytes: YAML text in a ".json" file
// reached the YAML parser's hang without the YAML checks (found by
// fuzz_calibration in CI); a file with no known start is refused by name.
TEST(BadPinhole, ParserFollowsContentNotExtension) {
  expect_message(calib_error("yaml_in.json", "%YAML:1.trix]\n   s: \xcf"
                                             "2\n \n---\n-"),
                 "yaml_in.json", "line 2",
                 "first field must start at the line start");
  const std::string yaml = pinhole_text(".yml");
  EXPECT_EQ(
      load_stereo_calibration(write("yaml_named.json", yaml))->image_width(),
      1280);
  expect_message(calib_error("no_header.yml", yaml.substr(yaml.find("---"))),
                 "no_header.yml", "", "must start with \"%YAML\"");
  expect_message(
      calib_error("bom.json", "\xEF\xBB\xBF" + pinhole_text(".json")),
      "bom.json", "", "'{' (JSON)");
}

TEST(BadPinhole, WrongTypes) {
  const std::string t = pinhole_text(".yml");
  expect_message(calib_error("w1.yml", replace(t, "image_width: 1280",
                                               "image_width: wide")),
                 "w1.yml", "image_width", "not a number");
  expect_message(
      calib_error("w2.yml", replace(t, "model: pinhole", "model: [1, 2]")),
      "w2.yml", "model", "not a string");
  expect_message(calib_error("w3.yml", replace(t, "image_width: 1280",
                                               "image_width: 12.5")),
                 "w3.yml", "image_width", "not an integer");
}

TEST(BadPinhole, NanInfHuge) {
  const std::string t = pinhole_text(".yml");
  const std::string fx = "1500.";
  expect_message(calib_error("n1.yml", replace(t, fx, ".nan")), "n1.yml", "K1",
                 "not finite");
  expect_message(calib_error("n2.yml", replace(t, fx, ".inf")), "n2.yml", "K1",
                 "not finite");
  expect_message(calib_error("n3.yml", replace(t, fx, "1.e+300")), "n3.yml",
                 "K1", "focal length");
  expect_message(calib_error("n4.yml", replace(t, "image_width: 1280",
                                               "image_width: 1000000000000")),
                 "n4.yml", "image_width", "");
  expect_message(calib_error("n4b.yml", replace(t, "image_width: 1280",
                                                "image_width: 1.e+12")),
                 "n4b.yml", "image_width", "out of range");
  expect_message(calib_error("n5.yml", replace(t, "image_height: 1024",
                                               "image_height: 99999999")),
                 "n5.yml", "image_height", "out of range");
}

TEST(BadPinhole, SingularKAndNonRotationR) {
  const std::string t = pinhole_text(".yml");
  // fx = 0: K is singular.
  expect_message(calib_error("s1.yml", replace(t, "1500.", "0.")), "s1.yml",
                 "K1", "not a camera matrix");
  // R scaled by 2: orthogonal directions but not a rotation.
  const auto m = load_stereo_calibration(write("p.yml", t));
  auto p = dynamic_cast<const PinholeStereoModel &>(*m).params();
  p.R *= 2;
  cv::FileStorage fs(kDir + "/r2.yml", cv::FileStorage::WRITE);
  write_pinhole_stereo(fs, p);
  fs.release();
  expect_message(error_of([&] { load_stereo_calibration(kDir + "/r2.yml"); }),
                 "r2.yml", "R", "not a rotation");
  // A reflection (det -1).
  p.R = Eigen::Matrix3d::Identity();
  p.R(0, 0) = -1;
  cv::FileStorage fs2(kDir + "/r3.yml", cv::FileStorage::WRITE);
  write_pinhole_stereo(fs2, p);
  fs2.release();
  expect_message(error_of([&] { load_stereo_calibration(kDir + "/r3.yml"); }),
                 "r3.yml", "R", "not a rotation");
}

// -------------------------------------------------------------------- dlt
DltStereo dlt_from_rig() {
  const PinholeStereoModel pin(test::make_rig(300, 1500, 768, 494));
  DltStereo d;
  d.image_width = 768;
  d.image_height = 494;
  d.world_offset_mm = Eigen::Vector3d::Zero();
  d.world_scale_mm = Eigen::Vector3d::Ones();
  // The calibration world 1 m in front of the rig: a DLT normalises by
  // P(2,3), which is 0 for a world origin at the left camera centre.
  Eigen::Matrix4d world_to_left = Eigen::Matrix4d::Identity();
  world_to_left(2, 3) = 1000;
  for (int v = 0; v < 2; ++v)
    d.cam[v].a = dlt_parameters(pin.projection_matrix(v) * world_to_left);
  return d;
}

std::string dlt_error(const std::string &name, const DltStereo &d) {
  const std::string path = kDir + "/" + name;
  mkdir(kDir.c_str(), 0755);
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  write_dlt_stereo(fs, d);
  fs.release();
  return error_of([&] { load_stereo_calibration(path); });
}

TEST(BadDlt, GoodFileLoads) {
  const std::string path = kDir + "/dlt.yml";
  mkdir(kDir.c_str(), 0755);
  save_stereo_calibration(DltStereoModel(dlt_from_rig()), path);
  const auto m = load_stereo_calibration(path);
  EXPECT_EQ(m->model_name(), "dlt");
  expect_message(error_of([&] { m->check_image_size(1280, 494, "stream"); }),
                 "dlt.yml", "image_width", "stream is 1280x494");
}

TEST(BadDlt, DegenerateThreeByThree) {
  DltStereo d = dlt_from_rig();
  d.cam[1].a = {1, 0, 0, 0, 0, 1,
                0, 0, 0, 0, 0}; // rows (1 0 0),(0 1 0),(0 0 0)
  expect_message(dlt_error("deg.yml", d), "deg.yml", "cam2_dlt", "degenerate");
  d = dlt_from_rig();
  d.cam[0].a.fill(0);
  expect_message(dlt_error("zero.yml", d), "zero.yml", "cam1_dlt",
                 "degenerate");
}

TEST(BadDlt, NanHugeAndCounts) {
  DltStereo d = dlt_from_rig();
  d.cam[0].df[3] = std::numeric_limits<double>::quiet_NaN();
  expect_message(dlt_error("nan.yml", d), "nan.yml", "cam1_df", "not finite");
  d = dlt_from_rig();
  d.world_scale_mm.x() = 0;
  expect_message(dlt_error("scale.yml", d), "scale.yml", "world_scale_mm",
                 "zero");
  d = dlt_from_rig();
  d.image_width = 2000000000;
  expect_message(dlt_error("huge.yml", d), "huge.yml", "image_width",
                 "out of range");
  d = dlt_from_rig();
  d.cam[1].dg.resize(6);
  expect_message(dlt_error("count.yml", d), "count.yml", "cam2_dg",
                 "expected 10 values, got 6");
}

// lens_model: brown files name their own fields; polynomial files (and
// files written before the field existed) load without it.
TEST(BadDlt, LensModel) {
  DltStereo d = dlt_from_rig();
  for (auto &c : d.cam)
    c.lens = DltLens::kBrown;
  const std::string path = kDir + "/brown.yml";
  save_stereo_calibration(DltStereoModel(d), path);
  std::ifstream in(path);
  const std::string good(std::istreambuf_iterator<char>(in), {});
  EXPECT_EQ(good.find("cam1_df"), std::string::npos) << good;
  EXPECT_NO_THROW(load_stereo_calibration(path));
  expect_message(calib_error("fisheye.yml", replace(good, "lens_model: brown",
                                                    "lens_model: fisheye")),
                 "fisheye.yml", "lens_model", "'fisheye' is not polynomial");
  expect_message(calib_error("number.yml", replace(good, "lens_model: brown",
                                                   "lens_model: 3")),
                 "number.yml", "lens_model", "not a string");
  expect_message(calib_error("nok.yml", replace(good, "cam2_lens_k", "cam2_x")),
                 "nok.yml", "cam2_lens_k", "");
  d.cam[1].k[0] = std::numeric_limits<double>::infinity();
  expect_message(dlt_error("infk.yml", d), "infk.yml", "cam2_lens_k",
                 "not finite");
  d = dlt_from_rig();
  d.cam[1].lens = DltLens::kBrown;
  expect_message(error_of([&] { DltStereoModel m(d, "mixed.yml"); }),
                 "mixed.yml", "lens_model", "the two cameras differ");
}

TEST(BadDlt, ThesisTextFile) {
  const std::string good = thesis_coefficients_text(dlt_from_rig());
  EXPECT_NO_THROW(load_stereo_calibration(write("good.txt", good)));
  // Truncated anywhere: names the row that ran short.
  for (size_t cut : {size_t(0), size_t(3), good.size() / 2, good.size() - 30})
    expect_message(calib_error("cut.txt", good.substr(0, cut)), "cut.txt",
                   "row", "");
  const auto nl = good.find('\n');
  expect_message(calib_error("word.txt", good.substr(0, nl + 1) + "abc " +
                                             good.substr(nl + 1)),
                 "word.txt", "row 1", "'abc'");
  expect_message(calib_error("nan.txt", good.substr(0, nl + 1) + "nan " +
                                            good.substr(nl + 1)),
                 "nan.txt", "row 1", "");
  expect_message(calib_error("inf.txt", good.substr(0, nl + 1) + "1e999 " +
                                            good.substr(nl + 1)),
                 "inf.txt", "row 1", "");
  expect_message(calib_error("extra.txt", good + "\n1 2 3\n"), "extra.txt",
                 "row 14", "unexpected data");
  // All zero coefficients: the DLT 3x3 part is singular.
  std::string zeros;
  for (char c : good)
    zeros += (c == '\n' || c == ' ') ? c : (c == '-' || c == '.' ? ' ' : '0');
  const std::string msg = calib_error("zeros.txt", zeros);
  EXPECT_NE(msg.find("zeros.txt"), std::string::npos) << msg;
}

TEST(BadCalibration, MissingFileAndExtension) {
  expect_message(error_of([] { load_stereo_calibration(kDir + "/none.yml"); }),
                 "none.yml", "", "cannot read");
  expect_message(error_of([] { load_stereo_calibration(kDir); }),
                 "poscom_bad_files", "extension", "expected");
  mkdir((kDir + "/dir.yml").c_str(), 0755);
  expect_message(error_of([] { load_stereo_calibration(kDir + "/dir.yml"); }),
                 "dir.yml", "", "cannot read");
}

// ---------------------------------------------------------------- catalog
const char *kCatalog = R"({ "poscom_catalog": 1,
  "targets": [ { "id": 1, "ratio": 0.146, "tolerance": 0.030 },
               { "id": 4, "ratio": 0.218, "tolerance": 0.030 } ] })";

std::string catalog_error(const std::string &text) {
  return error_of([&] { parse_catalog_json(text, "cat.json"); });
}

TEST(BadCatalog, EveryCase) {
  EXPECT_EQ(parse_catalog_json(kCatalog, "cat.json").size(), 2u);
  const std::string t = kCatalog;
  for (size_t cut : {size_t(0), size_t(10), t.size() / 2, t.size() - 2})
    expect_message(catalog_error(t.substr(0, cut)), "cat.json", "", "JSON");
  expect_message(catalog_error(replace(t, "0.146", "\"0.146\"")), "cat.json",
                 "ratio", "");
  expect_message(catalog_error(replace(t, "\"id\": 1", "\"id\": 1.5")),
                 "cat.json", "id", "");
  expect_message(catalog_error(replace(t, "\"id\": 4", "\"id\": 1")),
                 "cat.json", "id", "duplicate");
  expect_message(catalog_error(replace(t, "0.146", "NaN")), "cat.json", "",
                 "JSON");
  expect_message(catalog_error(replace(t, "0.146", "1e999")), "cat.json", "",
                 "");
  expect_message(catalog_error(replace(t, "\"id\": 1", "\"id\": 1e30")),
                 "cat.json", "id", "");
  expect_message(catalog_error(replace(t, "0.146", "-3")), "cat.json", "ratio",
                 "");
  expect_message(catalog_error("[1, 2]"), "cat.json", "", "object");
  expect_message(error_of([] { load_catalog(kDir + "/none.json"); }),
                 "none.json", "", "cannot open");
}

// -------------------------------------------------------------- world map
const char *kMap = R"({ "poscom_world_map": 1, "frame": "cell",
  "targets": [ { "id": 4, "position_mm": [100, 0, 1000],
                 "rotation": [1,0,0, 0,1,0, 0,0,1] },
               { "id": 6, "position_mm": [300, 0, 1000],
                 "rotation": [1,0,0, 0,1,0, 0,0,1] } ] })";

std::string map_error(const std::string &text) {
  return error_of([&] { parse_world_map_json(text, "map.json"); });
}

TEST(BadWorldMap, EveryCase) {
  EXPECT_EQ(parse_world_map_json(kMap, "map.json").targets.size(), 2u);
  const std::string t = kMap;
  for (size_t cut : {size_t(0), size_t(10), t.size() / 2, t.size() - 2})
    expect_message(map_error(t.substr(0, cut)), "map.json", "", "JSON");
  expect_message(map_error(replace(t, "[100, 0, 1000]", "[100, 0]")),
                 "map.json", "position_mm", "expected an array of 3");
  expect_message(map_error(replace(t, "[100, 0, 1000]", "[100, \"0\", 1000]")),
                 "map.json", "position_mm", "not a finite number");
  expect_message(map_error(replace(t, "[100, 0, 1000]", "[100, 0, 1e999]")),
                 "map.json", "", "");
  expect_message(map_error(replace(t, "[100, 0, 1000]", "[1e300, 0, 1000]")),
                 "map.json", "position_mm", "out of range");
  expect_message(map_error(replace(t, "\"id\": 6", "\"id\": 4")), "map.json",
                 "id", "duplicate id 4");
  expect_message(
      map_error(replace(t, "[1,0,0, 0,1,0, 0,0,1]", "[1,0,0, 0,1,0, 0,0,0]")),
      "map.json", "rotation", "not a rotation");
  expect_message(
      map_error(replace(t, "[1,0,0, 0,1,0, 0,0,1]", "[2,0,0, 0,2,0, 0,0,2]")),
      "map.json", "rotation", "not a rotation");
  expect_message(map_error(replace(t, "\"id\": 4", "\"id\": \"4\"")),
                 "map.json", "id", "not an integer");
}

// -------------------------------------------------------- correspondences
const char *kCsv = "x,y,z,f1,g1,f2,g2\n"
                   "0,0,1000,640.5,512.25,600.1,511.0\n"
                   "10,-5,1100,650,500,610,501\n";

std::string csv_error(const std::string &text) {
  return error_of([&] { parse_correspondences_csv(text, "c.csv"); });
}

TEST(BadCorrespondences, EveryCase) {
  EXPECT_EQ(parse_correspondences_csv(kCsv, "c.csv").size(), 2u);
  const std::string t = kCsv;
  expect_message(csv_error(""), "c.csv", "header", "missing");
  expect_message(csv_error(t.substr(0, t.size() - 6)), "c.csv", "line 3", "");
  expect_message(csv_error(replace(t, "640.5", "abc")), "c.csv", "line 2",
                 "'abc' is not a number");
  expect_message(csv_error(replace(t, "640.5", "nan")), "c.csv", "line 2",
                 "not finite");
  expect_message(csv_error(replace(t, "640.5", "inf")), "c.csv", "line 2",
                 "not finite");
  expect_message(csv_error(replace(t, "640.5", "1e999")), "c.csv", "line 2",
                 "");
  expect_message(csv_error(replace(t, "640.5", "1e300")), "c.csv", "line 2",
                 "out of range");
  expect_message(csv_error(replace(t, "x,y,z,", "x,y,")), "c.csv", "", "");
}

// ------------------------------------------------------ detection lines
std::string det_line(const std::string &frame, const std::string &vertex0) {
  std::string v = "[" + vertex0;
  for (int i = 1; i < 8; ++i)
    v += ",[" + std::to_string(100 + 10 * i) + ",200]";
  return R"({"frame":)" + frame + R"(,"pts_ns":0,"view":"left","targets":[)" +
         R"({"id":4,"ratio":0.2,"center_px":[130,210],"vertices_px":)" + v +
         "]}]}";
}

std::string det_error(const std::string &text) {
  DetectionSequence seq;
  return error_of([&] { read_detection_lines(text, "d.jsonl", -1, seq); });
}

TEST(BadDetectionLines, EveryCase) {
  DetectionSequence seq;
  read_detection_lines(det_line("1", "[100,200]"), "d.jsonl", -1, seq);
  ASSERT_EQ(seq.size(), 1u);
  const std::string good = det_line("1", "[100,200]");
  expect_message(det_error(good.substr(0, good.size() / 2)), "d.jsonl",
                 "line 1", "");
  expect_message(det_error(det_line("\"1\"", "[100,200]")), "d.jsonl", "frame",
                 "");
  expect_message(det_error(det_line("1.5", "[100,200]")), "d.jsonl", "frame",
                 "");
  expect_message(det_error(det_line("1e30", "[100,200]")), "d.jsonl", "frame",
                 "");
  expect_message(det_error(det_line("1", "[100]")), "d.jsonl", "vertices_px",
                 "");
  expect_message(det_error(det_line("1", "[100,\"a\"]")), "d.jsonl",
                 "vertices_px", "");
  expect_message(det_error(det_line("1", "[100,1e999]")), "d.jsonl", "", "");
  expect_message(det_error(det_line("1", "[1e300,200]")), "d.jsonl",
                 "vertices_px", "");
  // The same id twice in one view of one frame is a detector problem, not
  // a file error: the reader keeps both, the Locator decides (see
  // test_locator_checks).
}

} // namespace
