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
#include <initializer_list>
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

/// One run of a tool and what it must give.
struct Check {
  std::string args;
  /// Text the first line of stderr must contain.
  std::string expect;
  int code;
};

struct Case {
  std::string tool;
  Check check;
};

/// The three files a tool cannot use, in the place of one file argument:
/// `before` + missing.<ext> / folder.<ext> / garbage.<ext> + `after`, each
/// named on the first line, exit code kFile.
std::vector<Check> unusable_files(const std::string &before,
                                  const std::string &ext,
                                  const std::string &after = "") {
  std::vector<Check> checks;
  for (const char *name : {"missing", "folder", "garbage"}) {
    const std::string file = name + ("." + ext);
    checks.push_back({before + file + after, file, kFile});
  }
  return checks;
}

/// The cases of one tool: `files`, then `more`.
std::vector<Case> tool(const char *name, const std::vector<Check> &files,
                       const std::vector<Check> &more) {
  std::vector<Case> cases;
  for (const auto *part : {&files, &more})
    for (const Check &c : *part)
      cases.push_back({name, c});
  return cases;
}

/// The cases of all tools, in order.
std::vector<Case> join(std::initializer_list<std::vector<Case>> tools) {
  std::vector<Case> all;
  for (const auto &t : tools)
    all.insert(all.end(), t.begin(), t.end());
  return all;
}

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
  const std::string &tool = GetParam().tool;
  const Check &c = GetParam().check;
  const ToolRun r = run_tool(tool, c.args);
  SCOPED_TRACE(tool + " " + c.args + "\nstderr:\n" + r.err);
  EXPECT_EQ(r.status, c.code);
  const std::string first = r.err.substr(0, r.err.find('\n'));
  EXPECT_NE(first.find(c.expect), std::string::npos) << first;
  EXPECT_EQ(r.err.find("terminate called"), std::string::npos);
  EXPECT_EQ(r.err.find("Assertion"), std::string::npos);
  EXPECT_EQ(r.err.find("OpenCV("), std::string::npos) << "raw cv::Exception";
}

const std::vector<Case> kCases = join({
    tool("poscom-calibrate",
         unusable_files("--model dlt --width 768 --height 494 --out o.yml ",
                        "csv"),
         {
             {"--bogus", "--bogus", kUsage},
             {"--model affine --width 768 --height 494 --out o.yml garbage.csv",
              "affine", kUsage},
             {"--model dlt --width -5 --height 494 --out o.yml garbage.csv",
              "--width", kUsage},
             {"--width 768 --height 494 --order 9 --out o.yml "
              "missing.csv",
              "--order", kUsage},
             {"--width 768 --height 494 missing.csv", "--out", kUsage},
             {"--width 768 --height 494 --lens fisheye --out o.yml "
              "missing.csv",
              "--lens", kUsage},
             {"--model pinhole --lens brown --width 768 --height 494 --out "
              "o.yml missing.csv",
              "--lens brown", kUsage},
             {"--lens brown --order 5 --width 768 --height 494 --out o.yml "
              "missing.csv",
              "--order", kUsage},
             {"--lens brown --width 768 --height 494 --out o.txt missing.csv",
              ".txt", kUsage},
             // --board
             {"--board chessboard:9x6 --left 'blank_*.png' --right "
              "'blank_*.png' --out o.yml",
              "--board", kUsage},
             {"--board charuco:5x4:40:30:DICT_1X1 --left 'blank_*.png' "
              "--right 'blank_*.png' --out o.yml",
              "DICT_1X1", kUsage},
             {"--model dlt --board chessboard:9x6:40 --left 'blank_*.png' "
              "--right 'blank_*.png' --out o.yml",
              "--board", kUsage},
             {"--board chessboard:9x6:40 --left 'blank_*.png' --out o.yml",
              "--right", kUsage},
             {"--left 'blank_*.png' --right 'blank_*.png' --out o.yml",
              "--board", kUsage},
             {"--board chessboard:9x6:40 --left 'blank_*.png' --right "
              "'blank_*.png' --out o.yml garbage.csv",
              "garbage.csv", kUsage},
             {"--board chessboard:9x6:40 --left 'nothing_*.png' --right "
              "'blank_*.png' --out o.yml",
              "nothing_*.png: no file matches", kFile},
             {"--board chessboard:9x6:40 --left 'blank_*.png' --right "
              "'blank_0.png' --out o.yml",
              "pairs must match", kFile},
             {"--board chessboard:9x6:40 --left garbage.png --right "
              "garbage.png --out o.yml",
              "garbage.png", kFile},
             {"--board chessboard:9x6:40 --left 'blank_*.png' --right "
              "'blank_*.png' --out o.yml",
              "camera 1: board found in 0 images, need at least 5", kFile},
             {"--board charuco:5x4:40:30:DICT_5X5_100 --left 'blank_*.png' "
              "--right 'blank_*.png' --min-pairs 3 --out o.yml",
              "camera 1: board found in 0 images, need at least 3", kFile},
         }),
    tool("poscom-locate",
         unusable_files("--calibration ", "yml", " a.png b.png"),
         {
             {"--calibration garbage.txt a.png b.png", "garbage.txt", kFile},
             {"--calibration garbage.json a.png b.png", "garbage.json", kFile},
             {"--bogus", "--bogus", kUsage},
             {"--calibration missing.yml --gamma abc a.png b.png", "--gamma",
              kUsage},
             {"--calibration missing.yml --reference left a.png b.png",
              "--reference", kUsage},
             {"--calibration missing.yml --rig a/b a.png b.png",
              "--rig: rig name 'a/b' may hold", kUsage},
             {"--calibration missing.yml a.png", "two images", kUsage},
             {"--calibration missing.yml --response-file garbage.json a.png "
              "b.png",
              "garbage.json", kFile},
             {"--calibration missing.yml --response-file folder.json a.png "
              "b.png",
              "folder.json", kFile},
             {"--calibration missing.yml --response maybe a.png b.png",
              "--response", kUsage},
         }),
    tool("poscom-collect", {},
         {
             {"--detections missing.jsonl --measured m.json", "missing.jsonl",
              kFile},
             {"--detections garbage.jsonl --measured garbage.json", "garbage",
              kFile},
             {"--detections folder.json --measured garbage.json", "folder.json",
              kFile},
             {"--bogus", "--bogus", kUsage},
             {"--vertices 5 --detections a --measured b", "--vertices", kUsage},
             {"--detections missing.jsonl --measured", "--measured", kUsage},
         }),
    tool("poscom-table51", unusable_files("--thesis-csv ", "csv"),
         {
             {"--poses abc", "--poses", kUsage},
             {"--order 4", "--order", kUsage},
             {"--thesis-csv missing.csv --order 4", "--order", kUsage},
             {"--lens cubic", "--lens", kUsage},
             {"--seed x", "--seed", kUsage},
             {"--bogus", "--bogus", kUsage},
         }),
    tool("poscom-target", unusable_files("--catalog ", "json", " --svg o.svg"),
         {
             {"--response garbage.csv --svg o.svg", "garbage.csv", kFile},
             {"--sheet a9 --svg o.svg", "a9", kUsage},
             {"--catalog missing.json --dpi 0 --svg o.svg", "--dpi", kUsage},
             {"--catalog missing.json", "no output", kUsage},
             {"--bogus", "--bogus", kUsage},
         }),
    tool("poscom-train", unusable_files("--id 4 ", "png", " --out o.json"),
         {
             {"--label-with missing.json x.png --out o.json", "missing.json",
              kFile},
             {"--id 4 missing.png --rect 1,2,3 --out o.json", "--rect", kUsage},
             {"--label-with missing.json x.png --probes 0", "--probes", kUsage},
             {"--id 4 --out o.json", "no images", kUsage},
             {"--id 4 missing.png --response-out r.json", "--response-out",
              kUsage},
             {"--bogus", "--bogus", kUsage},
         }),
    tool("poscom-choose", unusable_files("--table ", "csv"),
         {
             {"--table garbage.csv --confidence 2", "--confidence", kUsage},
             {"--table missing.csv --set 1,x", "--set", kUsage},
             {"--table", "--table", kUsage},
             {"--bogus", "--bogus", kUsage},
         }),
    tool("poscom-render", unusable_files("--out out --background ", "png"),
         {
             {"--out out --size 0x0", "size", kUsage},
             {"--out out --frames abc", "frames", kUsage},
             {"--bogus", "--bogus", kUsage},
         }),
});

INSTANTIATE_TEST_SUITE_P(Tools, ToolErrors, ::testing::ValuesIn(kCases));

} // namespace
