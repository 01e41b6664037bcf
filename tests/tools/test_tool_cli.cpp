// Every tool in tools/ explains itself and refuses what it does not know:
// --help exits 0 with the text on stdout, naming every option the tool's
// source accepts (and none it does not); an unknown option exits 2 with ONE
// line on stderr naming it. The tools are found from tools/*.cpp, so a new
// tool is covered without editing this file.
#include "test_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <pty.h>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

using poscom::test::build_dir;
using poscom::test::kInstrumentedDivisor;
using poscom::test::source_dir;

struct ToolRun {
  int status = -1; // exit code, or -signal
  std::string out, err;
  double seconds = 0;     // wall clock
  double cpu_seconds = 0; // user + system of the shell and the tool
};

std::string read_all(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string tmp_dir() {
  const std::string d = build_dir() + "/tests/tools/cli_tmp";
  std::filesystem::create_directories(d);
  return d;
}

ToolRun run(const std::string &tool, const std::string &args) {
  const std::string d = tmp_dir();
  const std::string cmd = "cd " + d + " && " + build_dir() + "/tools/" + tool +
                          " " + args + " >" + d + "/out.txt 2>" + d +
                          "/err.txt </dev/null";
  rusage before{}, after{};
  getrusage(RUSAGE_CHILDREN, &before);
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  ToolRun r;
  r.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  getrusage(RUSAGE_CHILDREN, &after);
  auto cpu = [](const rusage &u) {
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  r.cpu_seconds = cpu(after) - cpu(before);
  if (WIFEXITED(rc))
    r.status = WEXITSTATUS(rc);
  else if (WIFSIGNALED(rc))
    r.status = -WTERMSIG(rc);
  r.out = read_all(d + "/out.txt");
  r.err = read_all(d + "/err.txt");
  return r;
}

// tools/poscom-*.cpp: every tool the build makes (tools/meson.build fails
// when one of its list is missing).
std::vector<std::string> tools() {
  std::vector<std::string> out;
  for (const auto &e :
       std::filesystem::directory_iterator(source_dir() + "/tools")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("poscom-", 0) == 0 && e.path().extension() == ".cpp")
      out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every string literal "--name" in a tool's source: the options it parses
// (each one is a table entry or the name an error message gives).
std::set<std::string> options_in_source(const std::string &tool) {
  const std::string src = read_all(source_dir() + "/tools/" + tool + ".cpp");
  const std::regex lit("\"(--[a-z][a-z0-9-]*)\"");
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(src.begin(), src.end(), lit);
       it != std::sregex_iterator(); ++it)
    out.insert((*it)[1]);
  out.erase("--help");
  return out;
}

// The option names of the help's "Options:" section ("  --name ...").
std::set<std::string> options_in_help(const std::string &help) {
  const size_t begin = help.find("\nOptions:\n");
  const size_t end = help.find("\nExample:\n");
  std::set<std::string> out;
  if (begin == std::string::npos || end == std::string::npos)
    return out;
  const std::string section = help.substr(begin, end - begin);
  const std::regex line("\n  (--[a-z][a-z0-9-]*)");
  for (auto it = std::sregex_iterator(section.begin(), section.end(), line);
       it != std::sregex_iterator(); ++it)
    out.insert((*it)[1]);
  return out;
}

TEST(ToolCli, AllFourteenToolsAreFound) {
  const auto t = tools();
  EXPECT_EQ(t.size(), 14u);
  for (const char *name :
       {"poscom-render", "poscom-detect", "poscom-locate", "poscom-calibrate",
        "poscom-collect", "poscom-table51", "poscom-target", "poscom-train",
        "poscom-choose", "poscom-bench", "poscom-demo", "poscom-handeye",
        "poscom-serve", "poscom-fuse"})
    EXPECT_NE(std::find(t.begin(), t.end(), name), t.end()) << name;
}

TEST(ToolCli, HelpGoesToStdoutAndNamesEveryOption) {
  for (const std::string &tool : tools()) {
    for (const char *flag : {"--help", "-h"}) {
      SCOPED_TRACE(tool + " " + flag);
      const ToolRun r = run(tool, flag);
      EXPECT_EQ(r.status, 0);
      EXPECT_EQ(r.err, "");
      EXPECT_EQ(r.out.rfind("Usage: " + tool + " ", 0), 0u) << r.out;
      for (const char *part :
           {"\nOptions:\n", "\n  -h, --help",
            "\nExample:\n  " /* one command line */, "\nExit codes:\n  0 "})
        EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
      EXPECT_NE(r.out.find("\nExample:\n  " + tool), std::string::npos);
      const auto in_help = options_in_help(r.out);
      for (const std::string &o : options_in_source(tool))
        EXPECT_TRUE(in_help.count(o)) << o << " is parsed but not in --help";
      const auto in_source = options_in_source(tool);
      for (const std::string &o : in_help)
        EXPECT_TRUE(in_source.count(o)) << o << " is in --help only";
      std::istringstream lines(r.out);
      std::string line;
      while (std::getline(lines, line))
        EXPECT_LE(line.size(), 79u) << line;
    }
  }
}

// Unknown options: exit 2, one line naming the option, nothing on stdout,
// also before a plain argument or --help.
TEST(ToolCli, UnknownOptionExits2WithOneLineNamingIt) {
  for (const std::string &tool : tools()) {
    for (const std::string args :
         {"--bogus-option x.png", "--bogus-option --help"}) {
      SCOPED_TRACE(tool + " " + args);
      const ToolRun r = run(tool, args);
      EXPECT_EQ(r.status, 2);
      EXPECT_EQ(r.out, "");
      ASSERT_FALSE(r.err.empty());
      EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line:\n" << r.err;
      EXPECT_EQ(r.err.rfind(tool + ": ", 0), 0u) << r.err;
      EXPECT_NE(r.err.find("--bogus-option: unknown option"), std::string::npos)
          << r.err;
    }
  }
}

// The option name is checked before its value is read.
TEST(ToolCli, UnknownLastOptionIsNotAMissingValue) {
  ToolRun r = run("poscom-render", "--frames 2 --bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "poscom-render: --bogus: unknown option (see --help)\n");
  r = run("poscom-render", "--frames");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "poscom-render: --frames: needs a value (see --help)\n");
}

// The orders poscom-table51 accepts are the ones its --help states.
TEST(ToolCli, Table51HelpStatesTheOrders) {
  const ToolRun r = run("poscom-table51", "--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--order 3|5"), std::string::npos) << r.out;
  EXPECT_EQ(run("poscom-table51", "--order 5 --thesis-csv missing.csv").status,
            1);
  EXPECT_EQ(run("poscom-table51", "--order 4").status, 2);
}

// poscom-bench --help and --bogus answer at once instead of running the
// ~30 s benchmark. Most of what is left is loading OpenCV's ~140 shared
// libraries (0.18 s of CPU; 0.5 s wall with the machine's 2 cores at load
// 11), so CPU time is the figure asserted; wall time only has to stay far
// from the benchmark's. Under the sanitizers the loading alone took 0.51 s
// of CPU on a loaded machine: 1.5 s there, still 20x below the benchmark.
TEST(ToolCli, BenchHelpIsImmediate) {
  ToolRun r = run("poscom-bench", "--help");
  EXPECT_EQ(r.status, 0);
  std::printf("poscom-bench --help: %.3f s wall, %.3f s CPU\n", r.seconds,
              r.cpu_seconds);
  EXPECT_LT(r.cpu_seconds, kInstrumentedDivisor > 1 ? 1.5 : 0.5);
  EXPECT_LT(r.seconds, 3.0);
  EXPECT_NE(r.out.find("--only-ours"), std::string::npos);
  r = run("poscom-bench", "--bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_LT(r.cpu_seconds, 0.5);
  EXPECT_LT(r.seconds, 3.0);
  r = run("poscom-bench", "--frames 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--frames: 1 is out of range"), std::string::npos)
      << r.err;
}

// poscom-render -> poscom-locate: a pose line with the header of the
// contract ("source" names both images, no capture time in a tool) and the
// rendered targets where the truth has them.
TEST(ToolCli, LocatePoseLineHeaderAndPositions) {
  const std::string dir = tmp_dir() + "/locate";
  ToolRun r = run("poscom-render", "--out " + dir + " --size 640x512");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string left = dir + "/left_0000.png",
                    right = dir + "/right_0000.png";
  r = run("poscom-locate", "--calibration " + dir +
                               "/calib.yml --reference "
                               "left-camera --frame 5 " +
                               left + " " + right);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  const auto line = nlohmann::ordered_json::parse(r.out);
  std::vector<std::string> keys;
  for (auto it = line.begin(); it != line.end() && keys.size() < 5; ++it)
    keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"schema_version", "frame", "pts_ns",
                                            "capture_utc", "source"}));
  EXPECT_EQ(line["schema_version"], 1);
  EXPECT_EQ(line["frame"], 5);
  EXPECT_TRUE(line["pts_ns"].is_null());
  EXPECT_TRUE(line["capture_utc"].is_null());
  EXPECT_EQ(line["source"],
            nlohmann::ordered_json({{"left", left}, {"right", right}}));
  EXPECT_EQ(line["reference"], "left-camera");
  const auto truth = nlohmann::json::parse(read_all(dir + "/truth.json"));
  double worst_mm = 0;
  int located = 0;
  for (const auto &t : line["targets"])
    for (const auto &tt : truth["frames"][0]["targets"])
      if (tt["id"].get<int>() == t["id"].get<int>()) {
        double e2 = 0;
        for (int k = 0; k < 3; ++k)
          e2 += std::pow(t["position_mm"][k].get<double>() -
                             tt["center_left_mm"][k].get<double>(),
                         2);
        worst_mm = std::max(worst_mm, std::sqrt(e2));
        ++located;
      }
  std::printf("poscom-locate at 640x512: %d targets, worst position error "
              "%.3f mm\n",
              located, worst_mm);
  // At half size (640x512) six of the seven cards are located (measured:
  // worst 0.09 mm); at full size all seven are.
  EXPECT_GE(located, 6);
  EXPECT_LT(worst_mm, 0.5);
}

// Runs `argv` with stderr on a pseudo-terminal; returns what it wrote there.
std::string stderr_on_terminal(const std::vector<std::string> &argv) {
  int master = -1, slave = -1;
  if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0)
    return "openpty failed";
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(slave, STDERR_FILENO);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    close(master);
    std::vector<char *> args;
    for (const auto &a : argv)
      args.push_back(const_cast<char *>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(slave);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(master, buf, sizeof buf)) > 0) // EIO once the child is gone
    out.append(buf, size_t(n));
  close(master);
  int status = 0;
  waitpid(pid, &status, 0);
  return out;
}

// Progress lines appear only when stderr is a terminal; a pipe or a log
// file gets nothing.
TEST(ToolCli, ProgressOnlyOnATerminal) {
  const std::string out_dir = tmp_dir() + "/render";
  const std::string exe = build_dir() + "/tools/poscom-render";
  const std::string tty = stderr_on_terminal(
      {exe, "--out", out_dir, "--frames", "3", "--size", "64x48"});
  EXPECT_NE(tty.find("poscom-render: frames 0/3"), std::string::npos) << tty;
  // Cleared at the end: the last thing written erases the line.
  EXPECT_EQ(tty.substr(tty.size() >= 4 ? tty.size() - 4 : 0), "\r\033[K");
  const ToolRun r =
      run("poscom-render", "--out " + out_dir + " --frames 3 --size 64x48");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(std::filesystem::exists(out_dir + "/right_0002.png"));
}

} // namespace
