// Progress of long work on stderr, only when stderr is a terminal: one
// line "<tool>: <what> k/n", rewritten in place, cleared at the end. Logs
// and pipes get nothing, so the tools' stderr stays one line per message.
#pragma once

#include <chrono>
#include <string>

namespace poscom {

class Progress {
public:
  /// `total` steps of `what`; 0 when the count is unknown.
  Progress(std::string tool, std::string what, int total);
  ~Progress();
  Progress(const Progress &) = delete;
  Progress &operator=(const Progress &) = delete;

  /// `done` steps are finished. Redraws at most every 100 ms (a terminal
  /// write per frame would cost more than some steps).
  void update(int done);
  /// Starts another phase with its own count.
  void phase(std::string what, int total);
  /// Clears the line (also done by the destructor).
  void finish();

  /// Whether stderr is a terminal (the only case that draws).
  static bool enabled();

private:
  void draw(int done);
  std::string tool_, what_;
  int total_;
  bool active_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

} // namespace poscom
