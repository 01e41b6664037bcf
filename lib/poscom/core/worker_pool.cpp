#include "poscom/core/worker_pool.h"

#include "poscom/core/error.h"

#include <condition_variable>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace poscom {

namespace {
// Set while a thread runs a part: a job it starts runs inline (the job
// lock is held, by this thread or another).
thread_local bool in_part = false;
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
  std::exception_ptr error;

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
    if (e && !error)
      error = e;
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
};

WorkerPool::WorkerPool(int threads) : impl_(std::make_unique<Impl>()) {
  if (threads < 1 || threads > 64)
    throw Error("threads: " + std::to_string(threads) +
                " is out of range (1..64)");
  impl_->threads = threads;
  for (int t = 1; t < threads; ++t)
    impl_->workers.emplace_back([this] { impl_->worker(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> l(impl_->m);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  for (auto &w : impl_->workers)
    w.join();
}

int WorkerPool::threads() const { return impl_->threads; }

int WorkerPool::free_threads() const { return in_part ? 1 : impl_->threads; }

void WorkerPool::run(int parts, const std::function<void(int)> &part) const {
  Impl &p = *impl_;
  std::unique_lock<std::mutex> job(p.job_mutex, std::defer_lock);
  if (p.workers.empty() || parts < 2 || in_part || !job.try_lock()) {
    for (int i = 0; i < parts; ++i)
      part(i);
    return;
  }
  std::unique_lock<std::mutex> l(p.m);
  p.part = &part;
  p.parts = parts;
  p.next = 0;
  p.finished = 0;
  p.error = nullptr;
  p.wake.notify_all();
  while (p.next < p.parts)
    p.run_part(l, p.next++);
  p.done.wait(l, [&] { return p.finished == p.parts; });
  p.part = nullptr;
  if (p.error)
    std::rethrow_exception(std::exchange(p.error, nullptr));
}

} // namespace poscom
