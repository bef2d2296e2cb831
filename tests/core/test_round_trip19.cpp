// SPDX-License-Identifier: AGPL-3.0-or-later
// Issue 10, session 19: bench_erosion reports the cache-line round trip between two threads next
// to each run (bench/round_trip.h), which tells the dev VM's fast and slow modes apart. The
// measure is a positive time per round trip, it stops when its time budget runs out (a loaded
// machine, where a round trip waits for the scheduler), and it has no value without a second
// usable CPU (a bench pinned with `taskset -c 1`) or round trip.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <pthread.h>
#include <sched.h>

#include "round_trip.h"

namespace tetdrill {
namespace {

TEST(RoundTrip19, IsAPositiveTimePerRoundTrip) {
  if (bench::usableCpus() < 2) GTEST_SKIP() << "one usable CPU";
  const auto us = bench::coreRoundTripUs(2000, std::chrono::seconds(2));
  ASSERT_TRUE(us.has_value());
  EXPECT_TRUE(std::isfinite(*us));
  EXPECT_GT(*us, 0.0);
  // An order of magnitude only: a round trip on a loaded machine may wait for a time slice.
  EXPECT_LT(*us, 1e5);
}

TEST(RoundTrip19, StopsWhenItsBudgetRunsOut) {
  if (bench::usableCpus() < 2) GTEST_SKIP() << "one usable CPU";
  const auto t0 = std::chrono::steady_clock::now();
  // 10^12 round trips would take days: the 20 ms budget ends it.
  const auto us = bench::coreRoundTripUs(1000000000000L, std::chrono::milliseconds(20));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(us.has_value());
  EXPECT_GT(*us, 0.0);
  EXPECT_LT(s, 10.0);
}

// Pinned to one CPU (as `taskset -c 1` pins a 1-thread bench), the two threads would share it and
// each round trip would wait for a time slice: no value, and at once.
TEST(RoundTrip19, NoValueOnOneUsableCpu) {
  if (bench::usableCpus() < 2) GTEST_SKIP() << "one usable CPU";
  cpu_set_t before;
  CPU_ZERO(&before);
  ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof before, &before), 0);
  int first = 0;
  while (!CPU_ISSET(first, &before)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof one, &one), 0);
  EXPECT_EQ(bench::usableCpus(), 1);
  const auto t0 = std::chrono::steady_clock::now();
  const auto us = bench::coreRoundTripUs(20000, std::chrono::milliseconds(20));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof before, &before), 0);
  EXPECT_FALSE(us.has_value());
  EXPECT_LT(s, 0.5);
  EXPECT_EQ(bench::usableCpus(), CPU_COUNT(&before));
}

TEST(RoundTrip19, NoRoundTripsNoValue) {
  EXPECT_FALSE(bench::coreRoundTripUs(0, std::chrono::milliseconds(20)).has_value());
  EXPECT_FALSE(bench::coreRoundTripUs(-5, std::chrono::milliseconds(20)).has_value());
}

}  // namespace
}  // namespace tetdrill
