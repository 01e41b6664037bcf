// A fixed set of threads that share the parts of one job: the targets of a
// frame, the rows of the coarse search, the regions of a tracked frame.
// The calling thread takes part, so a pool of 1 runs everything inline and
// starts no thread. Results must not depend on which thread ran a part:
// callers give each part its own output slot and merge them in part order.
//
// One job at a time: a job started while another runs (a second stream on
// the same detector, or a part that starts a job itself) runs inline on its
// caller's thread instead of waiting.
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
  /// The threads a job started here would run on: threads(), or 1 inside
  /// a part (such a job runs inline). Work that only pays when shared
  /// (tracing ahead, verifying every stripe at once) asks this first.
  int free_threads() const;

  /// Runs part(i) for every i in [0, parts) and returns when all are done.
  /// The first exception a part throws is rethrown here (the other parts
  /// still run).
  void run(int parts, const std::function<void(int)> &part) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace poscom
