// SPDX-License-Identifier: AGPL-3.0-or-later
// The round trip of one cache line between two threads (an atomic word passed back and forth),
// the number that tells the dev VM's two modes apart (doc/02-erosion.md, "Threads"): whether a
// second erosion thread pays depends on it (round_trip.h). Prints JSON; never fails on timing.
//   bench_pingpong [ROUND_TRIPS]   (default 200000; 5 runs, their median and range)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "round_trip.h"

int main(int argc, char** argv) {
  long trips = 200000;
  if (argc > 2 || (argc == 2 && (trips = std::strtol(argv[1], nullptr, 10)) <= 0)) {
    std::fprintf(stderr, "usage: bench_pingpong [ROUND_TRIPS > 0]\n");
    return 2;
  }
  std::vector<double> us;
  for (int run = 0; run < 5; ++run) {
    const auto rt = tetdrill::bench::coreRoundTripUs(trips, std::chrono::hours(1));
    if (!rt) {
      std::fprintf(stderr, "bench_pingpong: needs two usable CPUs\n");
      return 1;
    }
    us.push_back(*rt);
  }
  std::sort(us.begin(), us.end());
  std::printf(
      "{\"benchmark\": \"pingpong\", \"round_trips\": %ld, \"round_trip_us\": {\"p50\": %.3f, "
      "\"min\": %.3f, \"max\": %.3f}, \"hardware_threads\": %u}\n",
      trips, us[2], us.front(), us.back(), std::thread::hardware_concurrency());
  return 0;
}
