// SPDX-License-Identifier: AGPL-3.0-or-later
// The round trip of one cache line between two threads (an atomic word passed back and forth):
// the number that tells the dev VM's two modes apart (doc/02-erosion.md, "Threads"), measured by
// bench_pingpong and, next to each of its runs, by bench_erosion.
#pragma once
#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include <sched.h>

namespace tetdrill::bench {

// The CPUs this thread may run on (its affinity mask: `taskset -c 1` leaves one, whatever
// std::thread::hardware_concurrency says); a new thread inherits the mask.
inline int usableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) {
    return static_cast<int>(std::thread::hardware_concurrency());
  }
  return CPU_COUNT(&set);
}

// Microseconds per round trip over `trips` round trips (the caller sets the word to 1, the other
// thread sets it back to 0), or fewer when `budget` runs out first (checked every 64 trips, so
// that the clock's reads cost little of a round trip). Empty when this thread may use only one CPU
// (usableCpus), where each round trip would wait for the scheduler's time slice: a bench pinned
// with `taskset -c 1` once spent about 30 s here (64 time slices a check).
inline std::optional<double> coreRoundTripUs(long trips, std::chrono::milliseconds budget) {
  if (trips <= 0 || usableCpus() < 2) return std::nullopt;
  alignas(64) std::atomic<int> word{0};
  alignas(64) std::atomic<bool> stop{false};
  std::thread other([&word, &stop] {
    for (;;) {
      while (word.load(std::memory_order_acquire) != 1) {
        if (stop.load(std::memory_order_relaxed)) return;
      }
      word.store(0, std::memory_order_release);
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  long done = 0;
  while (done < trips) {
    word.store(1, std::memory_order_release);
    while (word.load(std::memory_order_acquire) != 0) {
    }
    ++done;
    if (done % 64 == 0 && std::chrono::steady_clock::now() - t0 > budget) break;
  }
  const auto t1 = std::chrono::steady_clock::now();
  stop.store(true, std::memory_order_relaxed);
  other.join();
  return std::chrono::duration<double, std::micro>(t1 - t0).count() / static_cast<double>(done);
}

}  // namespace tetdrill::bench
