// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: the small persistent pool that runs the parallel planning pass of an erosion
// step (walkParallel in erosion_parallel.cpp). Created once per hierarchy with
// ErosionParams::threads - 1 workers (the caller is thread 0); a step wakes them, and every thread
// that wakes in time shares the job. No thread is created per step. A copy of the state gets no
// pool (it makes its own when needed).
//
// Waiting: a worker that has finished a job spins for a short while (kWakeSpin) on the job
// counter before it blocks on a condition variable, and the caller spins for a short while
// (kDoneSpin) for the workers that joined before it blocks; a blocked thread costs one wake-up
// (tens of microseconds on a VM) where a spinning one reacts within a microsecond. The counters
// are atomics: a step with no sleeper makes no system call.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace tetdrill::core::hierarchy {

// One step of a spin: tells the core that this is a busy wait (less power, and the other
// hyperthread of the core, if any, runs faster).
inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

class ErosionThreads {
 public:
  // The spins (a job arrives every step, ~1 ms apart at 2 ms steps; the caller's wait is for a
  // worker's last root, rarely more than 100 us).
  static constexpr std::chrono::microseconds kWakeSpin{20};
  static constexpr std::chrono::microseconds kDoneSpin{300};

  explicit ErosionThreads(int threads);
  ~ErosionThreads();
  ErosionThreads(const ErosionThreads&) = delete;
  ErosionThreads& operator=(const ErosionThreads&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Runs job(t) on the caller (t = 0) and on each worker t that wakes before the caller is done
  // with it, and returns when all that started have finished: the job must share its work among
  // however many threads run it (a worker that has not started when the caller is done is not
  // waited for). Each thread runs a job at most once. The first exception a job throws is
  // rethrown here.
  void run(const std::function<void(int)>& job);
  // A hint that run() follows soon: a sleeping worker is woken now and spins for the job (for
  // at most kPrewakeSpin, then it blocks again), so that it joins without a wake-up's delay.
  // Costs nothing when no worker sleeps.
  void prewake();
  static constexpr std::chrono::microseconds kPrewakeSpin{400};

  // Test hook (every pool of the process): workers never join a job, as on a machine too loaded
  // for them to wake in time (the caller runs every job alone).
  static void setWorkersIdleForTest(bool idle) { idleForTest_.store(idle); }
  // Test hook (every pool of the process): called by a worker between seeing a new job and
  // joining it (to stall it there, as a preempted worker would be); nullptr for none.
  static void setBeforeJoinForTest(void (*hook)(int)) { beforeJoinForTest_.store(hook); }
  // Jobs a worker joined (statistics for tests and benchmarks).
  [[nodiscard]] std::uint64_t joinedJobs() const { return joined_.load(); }

 private:
  void loop(int t);
  void finishWorker();

  std::mutex m_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::atomic<const std::function<void(int)>*> job_{nullptr};
  // The job's generation (++ per run()) times 2, plus 1 while workers may still join it: one
  // word, so that a worker that saw generation g joins job g only, and only once (a worker that
  // read g and then lost the core until run() g + 1 had opened must not take that job for g,
  // run it, and then run it again as g + 1).
  std::atomic<std::uint64_t> state_{0};
  std::atomic<std::uint64_t> prewakes_{0};  // ++ per prewake()
  std::atomic<int> active_{0};              // workers joining or running a job
  std::atomic<int> sleepers_{0};            // workers blocked on wake_
  std::atomic<bool> callerWaiting_{false};  // the caller blocked on done_
  std::atomic<bool> stop_{false};
  static inline std::atomic<bool> idleForTest_{false};
  static inline std::atomic<void (*)(int)> beforeJoinForTest_{nullptr};
  std::atomic<std::uint64_t> joined_{0};
  std::exception_ptr error_;  // under m_
  std::vector<std::thread> workers_;
};

struct ErosionScratch;  // erosion.h

// The pool and the planning buffers, in the (copyable) hierarchy state: a copy starts empty and
// makes its own when it first erodes with several threads. Special members in
// erosion_parallel.cpp.
struct ErosionParallel {
  std::unique_ptr<ErosionThreads> pool;
  std::unique_ptr<ErosionScratch> scratch;
  // walkParallel's choice: the work of the last step it walked (erosion_parallel.cpp, stepWork),
  // and whether that step was walked in parallel.
  std::uint64_t lastWork = 0;
  bool inParallel = false;
  // The split of the near list (erosion_parallel.cpp, planAndApply): thread 0 starts at the first
  // root at or after this id, the workers at the front (~0u: none yet, a step with no history).
  std::uint32_t splitRoot = ~0u;
  ErosionParallel();
  ErosionParallel(const ErosionParallel& other);
  ErosionParallel& operator=(const ErosionParallel& other);
  ErosionParallel(ErosionParallel&& other) noexcept;
  ErosionParallel& operator=(ErosionParallel&& other) noexcept;
  ~ErosionParallel();
};

}  // namespace tetdrill::core::hierarchy
