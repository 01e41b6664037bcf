// Every non-detector tool on a missing file, an unreadable file (a folder, a
// file of garbage) and a bad option: one clear message naming the problem
// on the first line of stderr, no crash (no signal, no uncaught exception),
// and the tools' exit code (tools/common/cli_args.h): 1 for a file that cannot
// be used, 2 for a usage error. Options are checked before any file is read,
// so a bad option next to a bad file gives 2 and names the option.
#include "test_env.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <vector>

namespace {

struct ToolRun {
  int status = -1; // exit code, or -signal
  std::string err;
};

const std::string kTmp = "/tmp/poscom_hardening_tools";

ToolRun run_tool(const std::string &tool, const std::string &args) {
  const std::string exe = poscom::test::build_dir() + "/tools/" + tool;
  const std::string errf = kTmp + "/stderr.txt";
  const std::string cmd =
      "cd " + kTmp + " && " + exe + " " + args + " >/dev/null 2>" + errf;
  const int rc = std::system(cmd.c_str());
  ToolRun r;
  if (WIFEXITED(rc))
    r.status = WEXITSTATUS(rc);
  else if (WIFSIGNALED(rc))
    r.status = -WTERMSIG(rc);
  std::ifstream in(errf);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

constexpr int kFile = 1, kUsage = 2;

struct Case {
  const char *tool;
  const char *args;
  /// Text the first line of stderr must contain.
  const char *expect;
  int code;
};

class ToolErrors : public ::testing::TestWithParam<Case> {
protected:
  static void SetUpTestSuite() {
    mkdir(kTmp.c_str(), 0755);
    mkdir((kTmp + "/folder.json").c_str(), 0755);
    mkdir((kTmp + "/folder.yml").c_str(), 0755);
    mkdir((kTmp + "/folder.csv").c_str(), 0755);
    mkdir((kTmp + "/folder.png").c_str(), 0755);
    for (const char *name : {"garbage.json", "garbage.yml", "garbage.csv",
                             "garbage.txt", "garbage.png", "garbage.jsonl"}) {
      std::ofstream f(kTmp + "/" + name, std::ios::binary);
      f << "\x01\x02{[: \xff\xfe garbage \"\n,,,\n%YAML";
    }
    // Images without a board, for poscom-calibrate --board.
    for (int i = 0; i < 3; ++i)
      cv::imwrite(kTmp + "/blank_" + std::to_string(i) + ".png",
                  cv::Mat(48, 64, CV_8UC1, cv::Scalar(90 + 20 * i)));
  }
};

TEST_P(ToolErrors, ExitCodeAndOneClearMessage) {
  const Case c = GetParam();
  const ToolRun r = run_tool(c.tool, c.args);
  SCOPED_TRACE(std::string(c.tool) + " " + c.args + "\nstderr:\n" + r.err);
  EXPECT_EQ(r.status, c.code);
  const std::string first = r.err.substr(0, r.err.find('\n'));
  EXPECT_NE(first.find(c.expect), std::string::npos) << first;
  EXPECT_EQ(r.err.find("terminate called"), std::string::npos);
  EXPECT_EQ(r.err.find("Assertion"), std::string::npos);
  EXPECT_EQ(r.err.find("OpenCV("), std::string::npos) << "raw cv::Exception";
}

const Case kCases[] = {
    // poscom-calibrate
    {"poscom-calibrate",
     "--model dlt --width 768 --height 494 --out o.yml missing.csv",
     "missing.csv", kFile},
    {"poscom-calibrate",
     "--model dlt --width 768 --height 494 --out o.yml folder.csv",
     "folder.csv", kFile},
    {"poscom-calibrate",
     "--model dlt --width 768 --height 494 --out o.yml garbage.csv",
     "garbage.csv", kFile},
    {"poscom-calibrate", "--bogus", "--bogus", kUsage},
    {"poscom-calibrate",
     "--model affine --width 768 --height 494 --out o.yml garbage.csv",
     "affine", kUsage},
    {"poscom-calibrate",
     "--model dlt --width -5 --height 494 --out o.yml garbage.csv", "--width",
     kUsage},
    {"poscom-calibrate",
     "--width 768 --height 494 --order 9 --out o.yml "
     "missing.csv",
     "--order", kUsage},
    {"poscom-calibrate", "--width 768 --height 494 missing.csv", "--out",
     kUsage},
    // poscom-calibrate --board
    {"poscom-calibrate",
     "--board chessboard:9x6 --left 'blank_*.png' --right 'blank_*.png' "
     "--out o.yml",
     "--board", kUsage},
    {"poscom-calibrate",
     "--board charuco:5x4:40:30:DICT_1X1 --left 'blank_*.png' --right "
     "'blank_*.png' --out o.yml",
     "DICT_1X1", kUsage},
    {"poscom-calibrate",
     "--model dlt --board chessboard:9x6:40 --left 'blank_*.png' --right "
     "'blank_*.png' --out o.yml",
     "--board", kUsage},
    {"poscom-calibrate",
     "--board chessboard:9x6:40 --left 'blank_*.png' --out o.yml", "--right",
     kUsage},
    {"poscom-calibrate",
     "--left 'blank_*.png' --right 'blank_*.png' --out o.yml", "--board",
     kUsage},
    {"poscom-calibrate",
     "--board chessboard:9x6:40 --left 'blank_*.png' --right 'blank_*.png' "
     "--out o.yml garbage.csv",
     "garbage.csv", kUsage},
    {"poscom-calibrate",
     "--board chessboard:9x6:40 --left 'nothing_*.png' --right "
     "'blank_*.png' --out o.yml",
     "nothing_*.png: no file matches", kFile},
    {"poscom-calibrate",
     "--board chessboard:9x6:40 --left 'blank_*.png' --right 'blank_0.png' "
     "--out o.yml",
     "pairs must match", kFile},
    {"poscom-calibrate",
     "--board chessboard:9x6:40 --left garbage.png --right garbage.png "
     "--out o.yml",
     "garbage.png", kFile},
    {"poscom-calibrate",
     "--board chessboard:9x6:40 --left 'blank_*.png' --right 'blank_*.png' "
     "--out o.yml",
     "camera 1: board found in 0 images, need at least 5", kFile},
    {"poscom-calibrate",
     "--board charuco:5x4:40:30:DICT_5X5_100 --left 'blank_*.png' --right "
     "'blank_*.png' --min-pairs 3 --out o.yml",
     "camera 1: board found in 0 images, need at least 3", kFile},
    // poscom-locate
    {"poscom-locate", "--calibration missing.yml a.png b.png", "missing.yml",
     kFile},
    {"poscom-locate", "--calibration folder.yml a.png b.png", "folder.yml",
     kFile},
    {"poscom-locate", "--calibration garbage.yml a.png b.png", "garbage.yml",
     kFile},
    {"poscom-locate", "--calibration garbage.txt a.png b.png", "garbage.txt",
     kFile},
    {"poscom-locate", "--calibration garbage.json a.png b.png", "garbage.json",
     kFile},
    {"poscom-locate", "--bogus", "--bogus", kUsage},
    {"poscom-locate", "--calibration missing.yml --gamma abc a.png b.png",
     "--gamma", kUsage},
    {"poscom-locate", "--calibration missing.yml --reference left a.png b.png",
     "--reference", kUsage},
    {"poscom-locate", "--calibration missing.yml a.png", "two images", kUsage},
    // poscom-collect
    {"poscom-collect", "--detections missing.jsonl --measured m.json",
     "missing.jsonl", kFile},
    {"poscom-collect", "--detections garbage.jsonl --measured garbage.json",
     "garbage", kFile},
    {"poscom-collect", "--detections folder.json --measured garbage.json",
     "folder.json", kFile},
    {"poscom-collect", "--bogus", "--bogus", kUsage},
    {"poscom-collect", "--vertices 5 --detections a --measured b", "--vertices",
     kUsage},
    {"poscom-collect", "--detections missing.jsonl --measured", "--measured",
     kUsage},
    // poscom-table51
    {"poscom-table51", "--thesis-csv missing.csv", "missing.csv", kFile},
    {"poscom-table51", "--thesis-csv folder.csv", "folder.csv", kFile},
    {"poscom-table51", "--thesis-csv garbage.csv", "garbage.csv", kFile},
    {"poscom-table51", "--poses abc", "--poses", kUsage},
    {"poscom-table51", "--order 4", "--order", kUsage},
    {"poscom-table51", "--thesis-csv missing.csv --order 4", "--order", kUsage},
    {"poscom-table51", "--seed x", "--seed", kUsage},
    {"poscom-table51", "--bogus", "--bogus", kUsage},
    // poscom-target
    {"poscom-target", "--catalog missing.json --svg o.svg", "missing.json",
     kFile},
    {"poscom-target", "--catalog folder.json --svg o.svg", "folder.json",
     kFile},
    {"poscom-target", "--catalog garbage.json --svg o.svg", "garbage.json",
     kFile},
    {"poscom-target", "--response garbage.csv --svg o.svg", "garbage.csv",
     kFile},
    {"poscom-target", "--sheet a9 --svg o.svg", "a9", kUsage},
    {"poscom-target", "--catalog missing.json --dpi 0 --svg o.svg", "--dpi",
     kUsage},
    {"poscom-target", "--catalog missing.json", "no output", kUsage},
    {"poscom-target", "--bogus", "--bogus", kUsage},
    // poscom-train
    {"poscom-train", "--id 4 missing.png --out o.json", "missing.png", kFile},
    {"poscom-train", "--id 4 folder.png --out o.json", "folder.png", kFile},
    {"poscom-train", "--id 4 garbage.png --out o.json", "garbage.png", kFile},
    {"poscom-train", "--label-with missing.json x.png --out o.json",
     "missing.json", kFile},
    {"poscom-train", "--id 4 missing.png --rect 1,2,3 --out o.json", "--rect",
     kUsage},
    {"poscom-train", "--label-with missing.json x.png --probes 0", "--probes",
     kUsage},
    {"poscom-train", "--id 4 --out o.json", "no images", kUsage},
    {"poscom-train", "--bogus", "--bogus", kUsage},
    // poscom-choose
    {"poscom-choose", "--table missing.csv", "missing.csv", kFile},
    {"poscom-choose", "--table folder.csv", "folder.csv", kFile},
    {"poscom-choose", "--table garbage.csv", "garbage.csv", kFile},
    {"poscom-choose", "--table garbage.csv --confidence 2", "--confidence",
     kUsage},
    {"poscom-choose", "--table missing.csv --set 1,x", "--set", kUsage},
    {"poscom-choose", "--table", "--table", kUsage},
    {"poscom-choose", "--bogus", "--bogus", kUsage},
    // poscom-render
    {"poscom-render", "--out out --background missing.png", "missing.png",
     kFile},
    {"poscom-render", "--out out --background folder.png", "folder.png", kFile},
    {"poscom-render", "--out out --background garbage.png", "garbage.png",
     kFile},
    {"poscom-render", "--out out --size 0x0", "size", kUsage},
    {"poscom-render", "--out out --frames abc", "frames", kUsage},
    {"poscom-render", "--bogus", "--bogus", kUsage},
};

INSTANTIATE_TEST_SUITE_P(Tools, ToolErrors, ::testing::ValuesIn(kCases));

} // namespace
