// A fixed set of threads that share the parts of one job: the targets of a
// frame, the rows of the coarse search, the regions of a tracked frame.
// The calling thread takes part, so a pool of 1 runs everything inline and
// starts no thread. Results must not depend on which thread ran a part:
// callers give each part its own output slot and merge them in part order.
//
// One job at a time: a job started while another runs (a second stream on
// the same detector, or a part that starts a job itself) runs inline on its
// caller's thread instead of waiting (try_run declines it instead).
#pragma once

#include <functional>
#include <memory>

namespace poscom {

class WorkerPool {
public:
  /// threads in [1, 64]; throws poscom::Error otherwise.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool &) = delete;
  WorkerPool &operator=(const WorkerPool &) = delete;

  int threads() const;

  /// Runs part(i) for every i in [0, parts) and returns when all are done:
  /// on the pool's threads when it is free, else inline on this thread.
  /// Every part runs even when some throw; the exception of the lowest
  /// part that threw is rethrown here.
  void run(int parts, const std::function<void(int)> &part) const;

  /// The same, but only on the pool's threads: false, and no part run,
  /// when it would run inline (one thread, inside a part, another job
  /// running, fewer than 2 parts). For work that pays only when shared,
  /// such as tracing ahead of a sequential pass.
  bool try_run(int parts, const std::function<void(int)> &part) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace poscom
