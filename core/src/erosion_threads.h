// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: the small persistent pool that runs the parallel planning pass of an erosion
// step (walkParallel in erosion.cpp). Created once per hierarchy with ErosionParams::threads - 1
// workers (the caller is thread 0); a step wakes them, and every thread that wakes in time shares
// the job. No thread is created per step. A copy of the state gets no pool (it makes its own when
// needed).
#pragma once
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace tetdrill::core::hierarchy {

class ErosionThreads {
 public:
  explicit ErosionThreads(int threads);
  ~ErosionThreads();
  ErosionThreads(const ErosionThreads&) = delete;
  ErosionThreads& operator=(const ErosionThreads&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Runs job(t) on the caller (t = 0) and on each worker t that wakes before the caller is done
  // with it, and returns when all that started have finished: the job must share its work among
  // however many threads run it. The first exception a job throws is rethrown here.
  void run(const std::function<void(int)>& job);

 private:
  void loop(int t);

  std::mutex m_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* job_ = nullptr;
  std::uint64_t generation_ = 0;
  bool open_ = false;  // workers may still join the current job
  int active_ = 0;     // workers running it
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> workers_;
};

struct ErosionScratch;  // erosion.h

// The pool and the planning buffers, in the (copyable) hierarchy state: a copy starts empty and
// makes its own when it first erodes with several threads. Special members in erosion.cpp.
struct ErosionParallel {
  std::unique_ptr<ErosionThreads> pool;
  std::unique_ptr<ErosionScratch> scratch;
  ErosionParallel();
  ErosionParallel(const ErosionParallel& other);
  ErosionParallel& operator=(const ErosionParallel& other);
  ErosionParallel(ErosionParallel&& other) noexcept;
  ErosionParallel& operator=(ErosionParallel&& other) noexcept;
  ~ErosionParallel();
};

}  // namespace tetdrill::core::hierarchy
