#include "progress.h"

#include <cstdio>
#include <unistd.h>

namespace poscom {

bool Progress::enabled() { return isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string tool, std::string what, int total)
    : tool_(std::move(tool)), what_(std::move(what)), total_(total),
      active_(enabled()) {
  update(0);
}

Progress::~Progress() { finish(); }

void Progress::phase(std::string what, int total) {
  what_ = std::move(what);
  total_ = total;
  last_ = {};
  update(0);
}

void Progress::update(int done) {
  if (!active_)
    return;
  const auto now = std::chrono::steady_clock::now();
  if (done != 0 && done != total_ &&
      now - last_ < std::chrono::milliseconds(100))
    return;
  last_ = now;
  draw(done);
}

void Progress::draw(int done) {
  if (total_ > 0)
    std::fprintf(stderr, "\r\033[K%s: %s %d/%d", tool_.c_str(), what_.c_str(),
                 done, total_);
  else
    std::fprintf(stderr, "\r\033[K%s: %s", tool_.c_str(), what_.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::finish() {
  if (drawn_)
    std::fputs("\r\033[K", stderr);
  drawn_ = false;
}

} // namespace poscom
