// SPDX-License-Identifier: AGPL-3.0-or-later
// The persistent pool of the parallel erosion pass (erosion_threads.h).
#include "erosion_threads.h"

namespace tetdrill::core::hierarchy {

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

ErosionThreads::ErosionThreads(int threads) {
  workers_.reserve(static_cast<std::size_t>(threads > 1 ? threads - 1 : 0));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { loop(t); });
}

ErosionThreads::~ErosionThreads() {
  {
    const std::lock_guard<std::mutex> lock(m_);
    stop_.store(true);
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void ErosionThreads::prewake() {
  prewakes_.fetch_add(1);
  if (sleepers_.load() > 0) {
    { const std::lock_guard<std::mutex> lock(m_); }
    wake_.notify_all();
  }
}

void ErosionThreads::run(const std::function<void(int)>& job) {
  {
    // No worker runs a job here (the last run() waited for all that joined), so error_ is ours.
    const std::lock_guard<std::mutex> lock(m_);
    error_ = nullptr;
  }
  job_.store(&job);
  const std::uint64_t open = state_.load() + 3;  // the next generation, open (state_ is even)
  state_.store(open);
  if (sleepers_.load() > 0) {
    // A worker that counted itself a sleeper checks the generation under m_ before it blocks:
    // taking m_ here orders this notify after that check (no lost wake-up).
    { const std::lock_guard<std::mutex> lock(m_); }
    wake_.notify_all();
  }
  std::exception_ptr mine;
  try {
    job(0);
  } catch (...) {
    mine = std::current_exception();
  }
  // A worker that has not joined by now is not waited for (on a loaded machine its wake-up can
  // take a scheduler quantum): the job shares its work through an atomic counter, so it is done
  // by whoever ran it. Only the workers that joined are waited for. A worker joins by counting
  // itself in active_ and then checking state_; with both sequentially consistent, either it
  // sees the job closed (and leaves it alone) or the load of active_ below sees it.
  state_.store(open - 1);
  const Clock::time_point t0 = Clock::now();
  for (int i = 0; active_.load() != 0; ++i) {
    if ((i & 15) == 15 && Clock::now() - t0 > kDoneSpin) {
      std::unique_lock<std::mutex> lock(m_);
      callerWaiting_.store(true);
      done_.wait(lock, [this] { return active_.load() == 0; });
      callerWaiting_.store(false);
      break;
    }
    cpuRelax();
  }
  job_.store(nullptr);
  if (mine) std::rethrow_exception(mine);
  std::exception_ptr err;
  {
    const std::lock_guard<std::mutex> lock(m_);
    err = error_;
  }
  if (err) std::rethrow_exception(err);
}

void ErosionThreads::finishWorker() {
  if (active_.fetch_sub(1) == 1 && callerWaiting_.load()) {
    { const std::lock_guard<std::mutex> lock(m_); }
    done_.notify_one();
  }
}

void ErosionThreads::loop(int t) {
  std::uint64_t seen = 0;
  std::uint64_t hints = prewakes_.load();
  for (;;) {
    // Wait for the next job: spin a while (longer after a prewake), then block.
    Clock::time_point t0 = Clock::now();
    std::chrono::microseconds limit = kWakeSpin;
    for (int i = 0;; ++i) {
      if (stop_.load()) return;
      if (state_.load() >> 1 != seen) break;
      if ((i & 15) != 15) {
        cpuRelax();
        continue;
      }
      const std::uint64_t now = prewakes_.load();
      if (now != hints) {
        hints = now;
        t0 = Clock::now();
        limit = kPrewakeSpin;
        continue;
      }
      if (Clock::now() - t0 <= limit) continue;
      std::unique_lock<std::mutex> lock(m_);
      sleepers_.fetch_add(1);
      wake_.wait(lock, [&] {
        return stop_.load() || state_.load() >> 1 != seen || prewakes_.load() != hints;
      });
      sleepers_.fetch_sub(1);
      if (stop_.load()) return;
      hints = prewakes_.load();
      t0 = Clock::now();
      limit = kPrewakeSpin;
    }
    seen = state_.load() >> 1;
    if (void (*hook)(int) = beforeJoinForTest_.load()) hook(t);
    active_.fetch_add(1);
    // Job `seen` only, still open: a later job is left for the next turn of the loop.
    if (state_.load() != (seen << 1 | 1) || idleForTest_.load()) {
      finishWorker();  // the caller finished this job alone
      continue;
    }
    const std::function<void(int)>* job = job_.load();
    joined_.fetch_add(1, std::memory_order_relaxed);
    try {
      (*job)(t);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(m_);
      if (!error_) error_ = std::current_exception();
    }
    finishWorker();
  }
}

}  // namespace tetdrill::core::hierarchy
