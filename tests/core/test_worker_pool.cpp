// WorkerPool: every part runs exactly once, on more than one thread when
// there are, a part's exception reaches the caller, a job started inside a
// part or beside a running one runs inline, and bad sizes are refused.
#include "poscom/core/error.h"
#include "poscom/core/worker_pool.h"

#include <atomic>
#include <chrono>
#include <gtest/gtest.h>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace poscom {
namespace {

TEST(WorkerPool, EveryPartOnceOnSeveralThreads) {
  const WorkerPool pool(3);
  EXPECT_EQ(pool.threads(), 3);
  for (int job = 0; job < 200; ++job) {
    const int parts = 1 + job % 17;
    std::vector<std::atomic<int>> ran(parts);
    std::mutex m;
    std::set<std::thread::id> ids;
    pool.run(parts, [&](int i) {
      ++ran[i];
      if (job == 16) // 17 parts, long enough parts that the workers take some
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      std::lock_guard<std::mutex> l(m);
      ids.insert(std::this_thread::get_id());
    });
    for (int i = 0; i < parts; ++i)
      ASSERT_EQ(ran[i], 1) << "job " << job << " part " << i;
    if (job == 16) {
      EXPECT_GE(ids.size(), 2u);
    }
  }
}

TEST(WorkerPool, OneThreadRunsInline) {
  const WorkerPool pool(1);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<int> order;
  pool.run(5, [&](int i) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_FALSE(pool.try_run(5, [&](int) { ADD_FAILURE() << "ran"; }));
}

// The lowest part's exception, whatever thread ran it, pooled or inline;
// every part still runs.
TEST(WorkerPool, ExceptionReachesTheCaller) {
  const WorkerPool pool(2);
  for (int job = 0; job < 50; ++job)
    for (const bool nested : {false, true}) {
      std::atomic<int> ran{0};
      auto parts = [&](int i) {
        ++ran;
        if (i == 2 || i == 5)
          throw std::runtime_error("part " + std::to_string(i));
      };
      try {
        if (nested) // inside a part: inline
          pool.run(2, [&](int k) {
            if (k == 0)
              pool.run(8, parts);
          });
        else
          pool.run(8, parts);
        ADD_FAILURE() << "no exception";
      } catch (const std::runtime_error &e) {
        EXPECT_STREQ(e.what(), "part 2");
      }
      EXPECT_EQ(ran, 8); // the other parts still ran
    }
  // And the pool still works.
  std::atomic<int> after{0};
  pool.run(4, [&](int) { ++after; });
  EXPECT_EQ(after, 4);
}

TEST(WorkerPool, NestedAndConcurrentJobsRunInline) {
  const WorkerPool pool(2);
  std::atomic<int> inner{0}, declined{0};
  pool.run(4, [&](int) {
    declined += !pool.try_run(3, [&](int) { ADD_FAILURE() << "ran"; });
    pool.run(3, [&](int) { ++inner; });
  });
  EXPECT_EQ(inner, 12);
  EXPECT_EQ(declined, 4); // inside a part a job runs inline
  // Two callers at once: both complete, every part once.
  std::atomic<int> a{0}, b{0};
  std::thread other([&] {
    for (int k = 0; k < 100; ++k)
      pool.run(6, [&](int) { ++a; });
  });
  for (int k = 0; k < 100; ++k)
    pool.run(6, [&](int) { ++b; });
  other.join();
  EXPECT_EQ(a, 600);
  EXPECT_EQ(b, 600);
}

TEST(WorkerPool, BadSizesRefused) {
  EXPECT_THROW(WorkerPool(0), Error);
  EXPECT_THROW(WorkerPool(65), Error);
}

} // namespace
} // namespace poscom
