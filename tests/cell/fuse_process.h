// poscom-fuse as a child process of a test or a benchmark: stderr to a log
// file, its CPU time read when it ends.
#pragma once

#include "test_env.h"

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <string>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace poscom::test {

inline std::string fuse_exe() { return build_dir() + "/tools/poscom-fuse"; }

inline std::string read_all(const std::string &path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class FuseProcess {
public:
  FuseProcess(const std::vector<std::string> &args, const std::string &log)
      : log_(log) {
    // Emptied here, not in the child: a log of an earlier run read before
    // the child truncates it says "subscribed" too early.
    std::ofstream(log, std::ios::trunc);
    // Built before fork: the child of a threaded process (the test's
    // mosquitto clients) may only call async-signal-safe functions.
    const std::string exe = fuse_exe();
    std::vector<char *> argv{const_cast<char *>(exe.c_str())};
    for (const auto &a : args)
      argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL); // no orphan if the test dies
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 2);
      execv(exe.c_str(), argv.data());
      const char why[] = "cannot run poscom-fuse (POSCOM_BUILD_DIR?)\n";
      (void)!write(2, why, sizeof why - 1);
      _exit(127);
    }
  }
  ~FuseProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  FuseProcess(const FuseProcess &) = delete;
  FuseProcess &operator=(const FuseProcess &) = delete;

  /// Waits for "subscribed to" in the log.
  bool wait_subscribed(std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (read_all(log_).find("subscribed to") != std::string::npos)
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  /// The exit code once it ends by itself (-1: killed, or still running
  /// after `timeout`); its CPU time (user + system, s) in `cpu_s`.
  int wait_exit(std::chrono::milliseconds timeout, double *cpu_s = nullptr) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int status = 0;
      rusage u{};
      if (wait4(pid_, &status, WNOHANG, &u) == pid_) {
        pid_ = -1;
        if (cpu_s)
          *cpu_s = double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                   1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }

  /// SIGTERM (poscom-fuse flushes and prints its summary), then as
  /// wait_exit.
  int terminate(double *cpu_s = nullptr) {
    if (pid_ <= 0)
      return -1;
    kill(pid_, SIGTERM);
    return wait_exit(std::chrono::seconds(10), cpu_s);
  }

private:
  std::string log_;
  pid_t pid_ = -1;
};

} // namespace poscom::test
