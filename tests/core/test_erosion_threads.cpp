// SPDX-License-Identifier: AGPL-3.0-or-later
// The pool of the parallel erosion step (core/src/erosion_threads.h, issue 10 "Both cores"):
// spinning and blocking waits, the prewake hint, workers that never join, exceptions. Every run
// shares its items through an atomic counter, as walkParallel does; a job that is still running
// when run() has returned, an item done twice or never, or a hang fails these tests.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "erosion_threads.h"

namespace tetdrill {
namespace {

using core::hierarchy::ErosionThreads;

// One run over `items` items: each done exactly once, and no thread inside the job after run()
// returns (the caller waits for every worker that joined).
struct Round {
  std::vector<std::atomic<int>> done;
  std::atomic<std::size_t> next{0};
  std::atomic<int> inside{0};
  explicit Round(std::size_t items) : done(items) {}
};

void runRound(ErosionThreads& pool, Round& round, std::atomic<int>& joinedBy) {
  const std::function<void(int)> job = [&round, &joinedBy](int t) {
    round.inside.fetch_add(1);
    if (t > 0) joinedBy.fetch_add(1);
    for (;;) {
      const std::size_t i = round.next.fetch_add(1);
      if (i >= round.done.size()) break;
      // A little work (about a microsecond) before the item counts as done, so that a worker
      // often joins while the caller is busy, and is often inside an item when the caller runs
      // out of them.
      volatile double x = 1.0;
      for (int k = 0; k < 300; ++k) x = x * 1.0000001 + 1e-9;
      round.done[i].fetch_add(1);
    }
    round.inside.fetch_sub(1);
  };
  pool.run(job);
}

TEST(ErosionThreads, EveryItemOnceAndNoJobAfterRun) {
  for (int threads : {2, 3, 4}) {
    ErosionThreads pool(threads);
    std::atomic<int> joinedBy{0};
    for (int r = 0; r < 1500; ++r) {
      Round round(static_cast<std::size_t>(r % 200));
      runRound(pool, round, joinedBy);
      ASSERT_EQ(round.inside.load(), 0) << "a job still runs after run() returned";
      for (std::size_t i = 0; i < round.done.size(); ++i) {
        ASSERT_EQ(round.done[i].load(), 1) << "threads " << threads << " round " << r;
      }
      if (r % 500 == 499) {
        // Long gaps: the workers block (past kWakeSpin) and must be woken.
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      } else if (r % 7 == 0) {
        pool.prewake();  // a hint not always followed at once
        if (r % 14 == 0) std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
    }
    // On a 2-core machine the workers join most rounds; a loaded one may leave them out, but
    // never all of 1500.
    EXPECT_GT(joinedBy.load(), 0) << "threads " << threads;
    EXPECT_GT(pool.joinedJobs(), 0u);
  }
}

// Workers that never join (a loaded machine, where a wake-up takes a scheduler quantum): the
// caller does the whole job and does not wait for them.
TEST(ErosionThreads, CallerAloneWhenNoWorkerJoins) {
  ErosionThreads pool(3);
  ErosionThreads::setWorkersIdleForTest(true);
  std::atomic<int> joinedBy{0};
  for (int r = 0; r < 200; ++r) {
    Round round(100);
    runRound(pool, round, joinedBy);
    for (std::size_t i = 0; i < round.done.size(); ++i) ASSERT_EQ(round.done[i].load(), 1);
  }
  EXPECT_EQ(joinedBy.load(), 0);
  EXPECT_EQ(pool.joinedJobs(), 0u);
  ErosionThreads::setWorkersIdleForTest(false);
  // And they join again afterwards (a round that lasts long enough for any wake-up).
  std::atomic<bool> joined{false};
  const std::function<void(int)> job = [&joined](int t) {
    if (t > 0) {
      joined.store(true);
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    while (!joined.load() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) {
      std::this_thread::yield();
    }
  };
  pool.run(job);
  EXPECT_TRUE(joined.load());
}

// A worker that sees a job and then loses the core before it joins (a preempted thread): the
// caller finishes that job alone and starts the next one before the worker wakes. The worker
// must run the next job once, not once for the job it saw and again for the new one (a job run
// twice by one thread overwrote that thread's share of a step's counts: CI saw a 3-thread step
// report 0 visited nodes).
std::atomic<bool> gStallArmed{false};
std::atomic<bool> gStalled{false};
std::atomic<bool> gRelease{false};
void stallOnce(int /*t*/) {
  if (!gStallArmed.exchange(false)) return;
  gStalled.store(true);
  while (!gRelease.load()) std::this_thread::yield();
}

TEST(ErosionThreads, AWorkerStalledBeforeJoiningRunsTheNextJobOnce) {
  using Clock = std::chrono::steady_clock;
  ErosionThreads pool(2);
  gStallArmed.store(true);
  gStalled.store(false);
  gRelease.store(false);
  ErosionThreads::setBeforeJoinForTest(&stallOnce);
  std::atomic<int> first{0};
  const std::function<void(int)> a = [&first](int t) {
    if (t > 0) {
      first.fetch_add(1);
      return;
    }
    // The caller's share lasts until the worker has stalled (it saw this job).
    const auto t0 = Clock::now();
    while (!gStalled.load() && Clock::now() - t0 < std::chrono::seconds(20)) {
      std::this_thread::yield();
    }
  };
  pool.run(a);
  ASSERT_TRUE(gStalled.load()) << "the worker never saw the job";
  std::atomic<int> second{0};
  const std::function<void(int)> b = [&second](int t) {
    if (t > 0) {
      second.fetch_add(1);
      return;
    }
    gRelease.store(true);
    // Wait for the worker's first run of this job, then long enough for a second one (which
    // would follow within microseconds).
    const auto t0 = Clock::now();
    while (second.load() == 0 && Clock::now() - t0 < std::chrono::seconds(20)) {
      std::this_thread::yield();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  };
  pool.run(b);
  ErosionThreads::setBeforeJoinForTest(nullptr);
  EXPECT_EQ(first.load(), 0) << "the worker ran a job that had closed";
  EXPECT_EQ(second.load(), 1) << "the worker ran the next job other than once";
}

TEST(ErosionThreads, ExceptionsReachTheCaller) {
  ErosionThreads pool(2);
  // The caller's own.
  const std::function<void(int)> callerThrows = [](int t) {
    if (t == 0) throw std::runtime_error("caller");
  };
  EXPECT_THROW(pool.run(callerThrows), std::runtime_error);
  // A worker's: the caller waits until a worker has joined (and thrown) before it returns.
  std::atomic<bool> thrown{false};
  const std::function<void(int)> workerThrows = [&thrown](int t) {
    if (t > 0) {
      thrown.store(true);
      throw std::logic_error("worker");
    }
    const auto t0 = std::chrono::steady_clock::now();
    while (!thrown.load() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) {
      std::this_thread::yield();
    }
  };
  EXPECT_THROW(pool.run(workerThrows), std::logic_error);
  // The pool runs on after both.
  std::atomic<int> joinedBy{0};
  Round round(50);
  runRound(pool, round, joinedBy);
  for (std::size_t i = 0; i < round.done.size(); ++i) EXPECT_EQ(round.done[i].load(), 1);
}

// A pool destroyed while its workers spin after a prewake, or sleep, or were never used.
TEST(ErosionThreads, DestroyedInAnyState) {
  const auto t0 = std::chrono::steady_clock::now();
  { ErosionThreads pool(4); }
  {
    ErosionThreads pool(2);
    pool.prewake();
  }
  {
    ErosionThreads pool(3);
    std::atomic<int> joinedBy{0};
    Round round(10);
    runRound(pool, round, joinedBy);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

}  // namespace
}  // namespace tetdrill
