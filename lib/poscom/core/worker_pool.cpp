#include "poscom/core/worker_pool.h"

#include "poscom/core/error.h"

#include <condition_variable>
#include <exception>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace poscom {

namespace {
// Set while a thread runs a part: a job it starts runs inline (the job
// lock is held, by this thread or another).
thread_local bool in_part = false;

// The exception of the lowest-numbered part that threw, whatever thread
// ran it first: the same error for any number of threads.
struct FirstError {
  std::exception_ptr error;
  int part = -1;
  void keep(int i, std::exception_ptr e) {
    if (part < 0 || i < part) {
      part = i;
      error = std::move(e);
    }
  }
  void rethrow() {
    if (error)
      std::rethrow_exception(error);
  }
};
} // namespace

struct WorkerPool::Impl {
  int threads = 1;
  std::vector<std::thread> workers;
  std::mutex job_mutex; // held by the thread whose job runs
  // The job, all under m: its parts, the next one to take, how many are
  // done. Parts are a target or a band of rows (50 us and up), so taking
  // each under the lock costs nothing that shows.
  std::mutex m;
  std::condition_variable wake, done;
  const std::function<void(int)> *part = nullptr;
  int parts = 0, next = 0, finished = 0;
  bool stopping = false;
  FirstError error;

  // Runs part i with m unlocked, then counts it done.
  void run_part(std::unique_lock<std::mutex> &l, int i) {
    const std::function<void(int)> &f = *part;
    l.unlock();
    std::exception_ptr e;
    in_part = true;
    try {
      f(i);
    } catch (...) {
      e = std::current_exception();
    }
    in_part = false;
    l.lock();
    if (e)
      error.keep(i, std::move(e));
    if (++finished == parts)
      done.notify_all();
  }

  void worker() {
    std::unique_lock<std::mutex> l(m);
    for (;;) {
      wake.wait(l, [&] { return stopping || (part && next < parts); });
      if (stopping)
        return;
      run_part(l, next++);
    }
  }

  void stop() {
    {
      std::lock_guard<std::mutex> l(m);
      stopping = true;
    }
    wake.notify_all();
    for (auto &w : workers)
      w.join();
    workers.clear();
  }
};

WorkerPool::WorkerPool(int threads) : impl_(std::make_unique<Impl>()) {
  if (threads < 1 || threads > 64)
    throw Error("threads: " + std::to_string(threads) +
                " is out of range (1..64)");
  impl_->threads = threads;
  try {
    for (int t = 1; t < threads; ++t)
      impl_->workers.emplace_back([this] { impl_->worker(); });
  } catch (const std::system_error &e) {
    impl_->stop();
    throw Error("threads: could not start " + std::to_string(threads) +
                " threads (" + e.what() + ")");
  }
}

WorkerPool::~WorkerPool() { impl_->stop(); }

int WorkerPool::threads() const { return impl_->threads; }

void WorkerPool::run(int parts, const std::function<void(int)> &part) const {
  if (try_run(parts, part))
    return;
  FirstError error;
  for (int i = 0; i < parts; ++i) {
    try {
      part(i);
    } catch (...) {
      error.keep(i, std::current_exception());
    }
  }
  error.rethrow();
}

bool WorkerPool::try_run(int parts,
                         const std::function<void(int)> &part) const {
  Impl &p = *impl_;
  std::unique_lock<std::mutex> job(p.job_mutex, std::defer_lock);
  if (p.workers.empty() || parts < 2 || in_part || !job.try_lock())
    return false;
  std::unique_lock<std::mutex> l(p.m);
  p.part = &part;
  p.parts = parts;
  p.next = 0;
  p.finished = 0;
  p.error = FirstError{};
  p.wake.notify_all();
  while (p.next < p.parts)
    p.run_part(l, p.next++);
  p.done.wait(l, [&] { return p.finished == p.parts; });
  p.part = nullptr;
  FirstError error = std::move(p.error);
  l.unlock();
  error.rethrow();
  return true;
}

} // namespace poscom
