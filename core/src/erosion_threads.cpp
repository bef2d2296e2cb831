// SPDX-License-Identifier: AGPL-3.0-or-later
// The persistent pool of the parallel erosion pass (erosion_threads.h).
#include "erosion_threads.h"

namespace tetdrill::core::hierarchy {

ErosionThreads::ErosionThreads(int threads) {
  workers_.reserve(static_cast<std::size_t>(threads > 1 ? threads - 1 : 0));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { loop(t); });
}

ErosionThreads::~ErosionThreads() {
  {
    const std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void ErosionThreads::run(const std::function<void(int)>& job) {
  {
    const std::lock_guard<std::mutex> lock(m_);
    job_ = &job;
    open_ = true;
    active_ = 0;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  std::exception_ptr mine;
  try {
    job(0);
  } catch (...) {
    mine = std::current_exception();
  }
  // A worker that has not started by now is not waited for (on a loaded machine its wake-up can
  // take a scheduler quantum): the job shares its work through an atomic counter, so it is done
  // by whoever ran it. Only the workers that started are waited for.
  std::unique_lock<std::mutex> lock(m_);
  open_ = false;
  done_.wait(lock, [this] { return active_ == 0; });
  job_ = nullptr;
  if (mine) std::rethrow_exception(mine);
  if (error_) std::rethrow_exception(error_);
}

void ErosionThreads::loop(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(m_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (!open_) continue;  // the caller finished this job alone
      job = job_;
      ++active_;
    }
    std::exception_ptr err;
    try {
      (*job)(t);
    } catch (...) {
      err = std::current_exception();
    }
    {
      const std::lock_guard<std::mutex> lock(m_);
      if (err && !error_) error_ = err;
      if (--active_ == 0 && !open_) done_.notify_one();
    }
  }
}

}  // namespace tetdrill::core::hierarchy
