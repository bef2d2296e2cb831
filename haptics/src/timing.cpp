// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/timing.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cmath>

namespace tetdrill::haptics {

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::int64_t sleepUntil(std::int64_t deadlineNs, std::int64_t spinNs) {
  const std::int64_t wake = deadlineNs - spinNs;
  std::int64_t overshoot = 0;
  if (monotonicNs() < wake) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wake / 1000000000LL);
    ts.tv_nsec = static_cast<long>(wake % 1000000000LL);
    // An absolute deadline does not drift with the time spent computing; EINTR just retries.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
    overshoot = std::max<std::int64_t>(0, monotonicNs() - wake);
  }
  while (monotonicNs() < deadlineNs) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  return overshoot;
}

bool tryRealtimePriority(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
}

DurationHistogram::DurationHistogram(std::int64_t binNs, std::int64_t maxNs)
    : binNs_(std::max<std::int64_t>(1, binNs)),
      bins_(static_cast<std::size_t>(maxNs / std::max<std::int64_t>(1, binNs)) + 1, 0) {}

void DurationHistogram::record(std::int64_t ns) {
  if (ns < 0) ns = 0;
  const std::size_t b = std::min(bins_.size() - 1, static_cast<std::size_t>(ns / binNs_));
  ++bins_[b];
  ++count_;
  max_ = std::max(max_, ns);
  sum_ += static_cast<double>(ns);
}

void DurationHistogram::clear() {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = 0;
  max_ = 0;
  sum_ = 0.0;
}

double DurationHistogram::quantileUs(double q) const {
  if (count_ == 0) return 0.0;
  const auto target = static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * count_));
  std::uint64_t acc = 0;
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    acc += bins_[b];
    if (acc >= std::max<std::uint64_t>(1, target)) {
      const std::int64_t upper =
          std::min<std::int64_t>(static_cast<std::int64_t>(b + 1) * binNs_, max_);
      return static_cast<double>(upper) / 1000.0;
    }
  }
  return maxUs();
}

double DurationHistogram::meanUs() const {
  return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_) / 1000.0;
}

double DurationHistogram::fractionAtMost(std::int64_t ns) const {
  if (count_ == 0) return 1.0;
  std::uint64_t acc = 0;
  const std::size_t last = std::min(bins_.size(), static_cast<std::size_t>(ns / binNs_) + 1);
  for (std::size_t b = 0; b < last; ++b) acc += bins_[b];
  return static_cast<double>(acc) / static_cast<double>(count_);
}

}  // namespace tetdrill::haptics
