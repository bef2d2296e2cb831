// SPDX-License-Identifier: AGPL-3.0-or-later
// The round trip of one cache line between two threads (an atomic word passed back and forth),
// the number that tells the dev VM's two modes apart (doc/02-erosion.md, "Threads"): whether a
// second erosion thread pays depends on it. Prints JSON; never fails on timing.
//   bench_pingpong [ROUND_TRIPS]   (default 200000; 5 runs, their median and range)
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

// Microseconds per round trip: the caller sets the word to 1, the other thread sets it back to 0.
double roundTripUs(long trips) {
  alignas(64) std::atomic<int> word{0};
  std::thread other([&word, trips] {
    for (long i = 0; i < trips; ++i) {
      while (word.load(std::memory_order_acquire) != 1) {
      }
      word.store(0, std::memory_order_release);
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < trips; ++i) {
    word.store(1, std::memory_order_release);
    while (word.load(std::memory_order_acquire) != 0) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  other.join();
  return std::chrono::duration<double, std::micro>(t1 - t0).count() / static_cast<double>(trips);
}

}  // namespace

int main(int argc, char** argv) {
  long trips = 200000;
  if (argc > 2 || (argc == 2 && (trips = std::strtol(argv[1], nullptr, 10)) <= 0)) {
    std::fprintf(stderr, "usage: bench_pingpong [ROUND_TRIPS > 0]\n");
    return 2;
  }
  std::vector<double> us;
  for (int run = 0; run < 5; ++run) us.push_back(roundTripUs(trips));
  std::sort(us.begin(), us.end());
  std::printf(
      "{\"benchmark\": \"pingpong\", \"round_trips\": %ld, \"round_trip_us\": {\"p50\": %.3f, "
      "\"min\": %.3f, \"max\": %.3f}, \"hardware_threads\": %u}\n",
      trips, us[2], us.front(), us.back(), std::thread::hardware_concurrency());
  return 0;
}
