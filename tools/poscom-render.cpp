// poscom-render: render the default synthetic cell as a stereo sequence with
// ground truth (truth.json) and the rig's true calibration (calib.yml).
#include "cli_args.h"
#include "poscom/core/error.h"
#include "poscom/render/board_raster.h"
#include "poscom/render/scene.h"
#include "progress.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

namespace {

const poscom::ToolInfo kInfo = {
    "poscom-render", "[options]",
    "Renders the default POSCOM cell (two 1280x1024 cameras, the seven thesis "
    "targets; target id 10 moves along a smooth path from frame to frame) as "
    "a stereo sequence with its ground truth.\n\n"
    "Writes into --out: left_%04d.png, right_%04d.png (frames from 0), "
    "truth.json (per frame and target: id, ratio, T_world_target, 3D vertices "
    "in the world and the left camera frame, projected vertices and centre "
    "per view, in_view) and calib.yml (the true calibration, OpenCV "
    "FileStorage, the pinhole layout of docs/calibration-files.md; world = "
    "left camera frame). Shows the frames done on stderr when it is a "
    "terminal.\n\n"
    "With --board the frames show a calibration board instead of the "
    "targets, one pose per frame from a sequence that covers the common "
    "view at 850..1150 mm with tilts of 25..40 deg (input for "
    "poscom-calibrate --board; docs/board-calibration.md).",
    "poscom-render --out cell --frames 10 --noise 1 --clutter 20", ""};

struct Options {
  std::string out = ".";
  int frames = 1;
  long long seed = 1;
  double noise = 2, shot = 0, blur = 0.7, gamma = 1, black = 0, gain = 1;
  double gradient_x = 0, gradient_y = 0;
  std::string background;
  std::string board; // empty: the targets
  int clutter = 0, bit_depth = 8, width = 1280, height = 1024;
};

// Exit 2: the command line; exit 1: a file (cli_args.h).
[[noreturn]] void usage_fail(const std::string &msg) {
  throw poscom::UsageError(msg);
}
[[noreturn]] void fail(const std::string &msg) { throw poscom::Error(msg); }

// Wider than parse_int_arg: seeds go up to 2^62.
long long to_int(const std::string &opt, const std::string &v, long long lo,
                 long long hi) {
  char *end = nullptr;
  const long long i = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end || i < lo || i > hi)
    usage_fail(opt + ": '" + v + "' must be an integer in [" +
               std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return i;
}

void parse_size(const std::string &v, Options &o) {
  const size_t x = v.find('x');
  if (x == std::string::npos)
    usage_fail("--size: '" + v + "' must be WxH, e.g. 1280x1024");
  o.width = int(to_int("--size", v.substr(0, x), 16, 16384));
  o.height = int(to_int("--size", v.substr(x + 1), 16, 16384));
}

void parse_gradient(const std::string &v, Options &o) {
  const size_t c = v.find(',');
  o.gradient_x = poscom::parse_double_arg("--gradient", v.substr(0, c));
  o.gradient_y = c == std::string::npos
                     ? 0
                     : poscom::parse_double_arg("--gradient", v.substr(c + 1));
}

using poscom::ArgReader;

std::vector<poscom::Option> options(Options &o) {
  return {
      {"--out", "DIR", "output folder, created if missing (default: .)",
       [&](ArgReader &a) { o.out = a.value(); }},
      {"--frames", "N", "number of stereo frames, 1..100000 (default: 1)",
       [&](ArgReader &a) {
         o.frames = int(to_int(a.arg(), a.value(), 1, 100000));
       }},
      {"--seed", "S", "noise and clutter seed, 0..2^62 (default: 1)",
       [&](ArgReader &a) {
         o.seed = to_int(a.arg(), a.value(), 0, 1LL << 62);
       }},
      {"--noise", "SIGMA_DN", "read noise sigma in output DN (default: 2)",
       [&](ArgReader &a) { o.noise = a.number(); }},
      {"--shot", "E",
       "shot noise: electrons per output DN, 0 = none (default: 0)",
       [&](ArgReader &a) { o.shot = a.number(); }},
      {"--blur", "SIGMA_PX", "Gaussian defocus sigma in pixels (default: 0.7)",
       [&](ArgReader &a) { o.blur = a.number(); }},
      {"--gamma", "G",
       "camera response exponent: value = black + (white-black) * "
       "linear^G (default: 1, linear)",
       [&](ArgReader &a) { o.gamma = a.number(); }},
      {"--black", "DN", "black level in output DN (default: 0)",
       [&](ArgReader &a) { o.black = a.number(); }},
      {"--gain", "G",
       "lighting gain, 1 = reflectance 1 at full scale (default: 1)",
       [&](ArgReader &a) { o.gain = a.number(); }},
      {"--gradient", "G[,GY]",
       "linear lighting gradient across the image: the gain varies by +-G "
       "over the half diagonal (0.3 = +-30 %); G alone is along x "
       "(default: 0)",
       [&](ArgReader &a) { parse_gradient(a.value(), o); }},
      {"--background", "PHOTO",
       "image file used as background reflectance (default: none, a plain "
       "background)",
       [&](ArgReader &a) { o.background = a.value(); }},
      {"--clutter", "N",
       "procedural clutter shapes in the background, 0..100000 (default: 0)",
       [&](ArgReader &a) {
         o.clutter = int(to_int(a.arg(), a.value(), 0, 100000));
       }},
      {"--bit-depth", "8|16", "output bits per pixel (default: 8)",
       [&](ArgReader &a) {
         const std::string v = a.value();
         if (v != "8" && v != "16")
           usage_fail("--bit-depth: '" + v + "' is not 8 or 16");
         o.bit_depth = v == "8" ? 8 : 16;
       }},
      {"--board", "SPEC",
       "render a board instead of the targets: chessboard:COLSxROWS:SQUARE_MM"
       " or charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT as poscom-calibrate "
       "takes it (default: the targets)",
       [&](ArgReader &a) {
         o.board = a.value();
         try {
           poscom::parse_board_spec(o.board);
         } catch (const poscom::Error &e) {
           const std::string m = e.what(); // "board: '<spec>': ..."
           usage_fail("--board: " + m.substr(m.find('\'')));
         }
       }},
      {"--size", "WxH",
       "image size in pixels, 16..16384 each; the intrinsics scale with it "
       "(default: 1280x1024)",
       [&](ArgReader &a) { parse_size(a.value(), o); }},
  };
}

/// Scale intrinsics to another image size (pixel centres at integers).
void resize_cameras(poscom::Scene &s, int width, int height) {
  for (auto &c : s.cameras) {
    const double sx = double(width) / c.intrinsics.width;
    const double sy = double(height) / c.intrinsics.height;
    Eigen::Matrix3d &K = c.intrinsics.K;
    K(0, 0) *= sx;
    K(0, 1) *= sx;
    K(1, 1) *= sy;
    K(0, 2) = (K(0, 2) + 0.5) * sx - 0.5;
    K(1, 2) = (K(1, 2) + 0.5) * sy - 0.5;
    c.intrinsics.width = width;
    c.intrinsics.height = height;
  }
}

poscom::Scene base_scene(const Options &o) {
  poscom::Scene s = poscom::make_default_cell();
  resize_cameras(s, o.width, o.height);
  poscom::RenderConditions &c = s.conditions;
  c.seed = uint64_t(o.seed);
  c.read_noise_dn = o.noise;
  c.electrons_per_dn = o.shot;
  c.blur_sigma_px = o.blur;
  c.gamma = o.gamma;
  c.black_level = o.black;
  c.lighting_gain = o.gain;
  c.lighting_gradient = Eigen::Vector2d(o.gradient_x, o.gradient_y);
  c.background_image = o.background;
  c.clutter_count = o.clutter;
  c.bit_depth = o.bit_depth;
  if (!o.background.empty() && !std::filesystem::exists(o.background))
    fail("--background: " + o.background + ": no such file");
  return s;
}

void write_png(const std::string &path, const cv::Mat &image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception &e) {
    fail(path + ": cannot write: " + e.what());
  }
  if (!ok)
    fail(path + ": cannot write");
}

std::string frame_name(const char *view, int f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%04d.png", view, f);
  return buf;
}

void run(const Options &o) {
  const poscom::Scene base = base_scene(o);
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (!std::filesystem::is_directory(o.out))
    fail("--out: " + o.out + ": cannot create folder" +
         (ec ? ": " + ec.message() : ""));
  const std::filesystem::path dir(o.out);
  poscom::save_calibration(base, (dir / "calib.yml").string());
  // One frame per line: readable with any JSON parser, diffable by line.
  const std::string truth_path = (dir / "truth.json").string();
  std::ofstream out(truth_path);
  out << "{\"poscom_truth\": 1, \"frames\": [\n";
  poscom::Progress progress("poscom-render", "frames", o.frames);
  std::vector<Eigen::Isometry3d> board_poses;
  poscom::RenderBoard board;
  if (!o.board.empty()) {
    board.spec = poscom::parse_board_spec(o.board);
    board_poses = poscom::board_calibration_poses(board.spec, o.frames);
  }
  for (int f = 0; f < o.frames; ++f) {
    progress.update(f);
    poscom::Scene s = poscom::cell_at_frame(base, f);
    if (!o.board.empty()) {
      s.targets.clear();
      board.T_world_board = board_poses[size_t(f)]; // world = left camera
      s.boards = {board};
    }
    write_png((dir / frame_name("left", f)).string(),
              poscom::render_view(s, 0).image);
    write_png((dir / frame_name("right", f)).string(),
              poscom::render_view(s, 1).image);
    out << poscom::truth_json(s, f) << (f + 1 < o.frames ? ",\n" : "\n");
  }
  progress.finish();
  out << "]}\n";
  out.flush();
  if (!out)
    fail(truth_path + ": cannot write");
}

} // namespace

int main(int argc, char **argv) {
  return poscom::run_tool("poscom-render", [&] {
    Options o;
    if (!poscom::parse_command_line(argc, argv, kInfo, options(o)))
      return 0;
    run(o);
    return 0;
  });
}
