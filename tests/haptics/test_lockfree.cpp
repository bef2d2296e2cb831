// SPDX-License-Identifier: AGPL-3.0-or-later
// The lock-free hand-off buffers under real concurrency (run under TSan in CI).
#include <gtest/gtest.h>

#include <thread>

#include "tetdrill/haptics/lockfree.h"

namespace tetdrill::haptics {
namespace {

struct Pair {
  std::uint64_t a = 0;
  std::uint64_t b = 0;  // always 3 * a in a consistent snapshot
  double pad[6]{};
};

TEST(TripleBuffer, ReaderSeesConsistentIncreasingSnapshots) {
  TripleBuffer<Pair> buf;
  constexpr std::uint64_t kN = 200000;
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kN; ++i) buf.write(Pair{i, 3 * i, {}});
  });
  std::uint64_t last = 0, freshCount = 0;
  while (last < kN) {
    bool fresh = false;
    const Pair& p = buf.read(&fresh);
    ASSERT_EQ(p.b, 3 * p.a);
    ASSERT_GE(p.a, last);
    if (fresh) {
      ASSERT_GT(p.a, last);
      ++freshCount;
    }
    last = p.a;
  }
  writer.join();
  EXPECT_EQ(buf.read().a, kN);
  EXPECT_GT(freshCount, 0u);
}

TEST(TripleBuffer, NotFreshWithoutNewWrite) {
  TripleBuffer<int> buf(5);
  bool fresh = true;
  EXPECT_EQ(buf.read(&fresh), 5);
  EXPECT_FALSE(fresh);
  buf.write(7);
  EXPECT_EQ(buf.read(&fresh), 7);
  EXPECT_TRUE(fresh);
  EXPECT_EQ(buf.read(&fresh), 7);
  EXPECT_FALSE(fresh);
}

TEST(SpscQueue, DeliversEverythingInOrderAcrossThreads) {
  SpscQueue<std::uint32_t> q(256);
  constexpr std::uint32_t kN = 20000;
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kN;)
      if (q.push(i)) ++i;
  });
  std::uint32_t expect = 0, v = 0;
  while (expect < kN)
    if (q.pop(v)) {
      ASSERT_EQ(v, expect);
      ++expect;
    }
  producer.join();
  EXPECT_FALSE(q.pop(v));
}

TEST(SpscQueue, FullQueueRefusesInsteadOfWaiting) {
  SpscQueue<int> q(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99));
  int v = -1;
  EXPECT_TRUE(q.pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(q.push(4));
}

TEST(ChangedRootChannel, OverflowIsReportedAndGenerationsCount) {
  ChangedRootChannel ch(10, 4);
  for (int k = 0; k < 6; ++k) ch.publish(3);
  ch.publish(7);
  ch.publish(99);  // out of range: ignored
  EXPECT_EQ(ch.generation(3), 6u);
  EXPECT_EQ(ch.generation(7), 1u);
  EXPECT_TRUE(ch.takeOverflow());
  EXPECT_FALSE(ch.takeOverflow());
  std::uint32_t r = 0;
  int n = 0;
  while (ch.pop(r)) ++n;
  EXPECT_EQ(n, 4);
}

}  // namespace
}  // namespace tetdrill::haptics
