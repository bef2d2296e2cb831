// SPDX-License-Identifier: AGPL-3.0-or-later
// Issue 10, session 19: bench_erosion reports the cache-line round trip between two threads next
// to each run (bench/round_trip.h), which tells the dev VM's fast and slow modes apart. The
// measure is a positive time per round trip, it stops when its time budget runs out (a loaded
// machine, where a round trip waits for the scheduler), and it has no value without a second
// hardware thread or round trip.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "round_trip.h"

namespace tetdrill {
namespace {

TEST(RoundTrip19, IsAPositiveTimePerRoundTrip) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "one hardware thread";
  const auto us = bench::coreRoundTripUs(2000, std::chrono::seconds(2));
  ASSERT_TRUE(us.has_value());
  EXPECT_TRUE(std::isfinite(*us));
  EXPECT_GT(*us, 0.0);
  // An order of magnitude only: a round trip on a loaded machine may wait for a time slice.
  EXPECT_LT(*us, 1e5);
}

TEST(RoundTrip19, StopsWhenItsBudgetRunsOut) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "one hardware thread";
  const auto t0 = std::chrono::steady_clock::now();
  // 10^12 round trips would take days: the 20 ms budget ends it.
  const auto us = bench::coreRoundTripUs(1000000000000L, std::chrono::milliseconds(20));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(us.has_value());
  EXPECT_GT(*us, 0.0);
  EXPECT_LT(s, 10.0);
}

TEST(RoundTrip19, NoRoundTripsNoValue) {
  EXPECT_FALSE(bench::coreRoundTripUs(0, std::chrono::milliseconds(20)).has_value());
  EXPECT_FALSE(bench::coreRoundTripUs(-5, std::chrono::milliseconds(20)).has_value());
}

}  // namespace
}  // namespace tetdrill
