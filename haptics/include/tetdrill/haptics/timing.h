// SPDX-License-Identifier: AGPL-3.0-or-later
// Time keeping for the real-time loops: a monotonic clock, a sleep-then-spin wait for the haptic
// deadline, and a fixed-bin histogram (preallocated, so recording a sample never allocates).
#pragma once
#include <cstdint>
#include <vector>

namespace tetdrill::haptics {

/// Monotonic time in nanoseconds (CLOCK_MONOTONIC).
std::int64_t monotonicNs();

/// Waits until the absolute monotonic time `deadlineNs`: sleeps until `spinNs` before it, then
/// spins (a sleep alone wakes up 50-500 us late on a loaded virtual machine). Returns how late the
/// sleep itself woke up (ns; 0 when it did not sleep), which the caller may use to adapt spinNs.
std::int64_t sleepUntil(std::int64_t deadlineNs, std::int64_t spinNs);

/// Tries to make the calling thread SCHED_FIFO with the given priority; returns false (and leaves
/// the thread as it was) where that is not permitted.
bool tryRealtimePriority(int priority);

/// Histogram of durations with fixed bins of `binNs` up to `maxNs` (larger values go in the last
/// bin; the exact maximum is kept separately). record() is allocation-free.
class DurationHistogram {
 public:
  DurationHistogram(std::int64_t binNs, std::int64_t maxNs);
  void record(std::int64_t ns);
  void clear();
  [[nodiscard]] std::uint64_t count() const { return count_; }
  /// The q-quantile (0..1) in microseconds (upper edge of its bin, capped at the maximum).
  [[nodiscard]] double quantileUs(double q) const;
  [[nodiscard]] double maxUs() const { return static_cast<double>(max_) / 1000.0; }
  [[nodiscard]] double meanUs() const;
  /// Fraction of samples <= ns.
  [[nodiscard]] double fractionAtMost(std::int64_t ns) const;

 private:
  std::int64_t binNs_;
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
  double sum_ = 0.0;
};

}  // namespace tetdrill::haptics
