// SPDX-License-Identifier: AGPL-3.0-or-later
// Spatial hash ([THM*03]) against a brute-force overlap scan, with incremental insert/remove.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "tetdrill/core/error.h"
#include "tetdrill/core/spatial_hash.h"

namespace tetdrill::core {
namespace {

Aabb randomBox(std::mt19937& rng, double extent, double maxSize) {
  std::uniform_real_distribution<double> pos(-extent, extent), size(0.0, maxSize);
  Aabb b;
  for (int d = 0; d < 3; ++d) {
    b.lo[d] = pos(rng);
    b.hi[d] = b.lo[d] + size(rng);
  }
  return b;
}

TEST(SpatialHash, QueryMatchesBruteForceUnderIncrementalUpdates) {
  std::mt19937 rng(1234);
  const std::uint32_t n = 600;
  // A small table forces many hash collisions between distinct cells.
  SpatialHash hash(1.5, 97, n);
  std::vector<Aabb> boxes(n);
  std::vector<bool> present(n, false);
  std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
  std::vector<std::uint32_t> got;
  for (int round = 0; round < 3000; ++round) {
    const std::uint32_t id = pick(rng);
    if (present[id] && rng() % 3 == 0) {
      hash.remove(id);
      present[id] = false;
    } else {
      boxes[id] = randomBox(rng, 20.0, 4.0);
      hash.insert(id, boxes[id]);
      present[id] = true;
    }
    if (round % 10 == 0) {
      const Aabb q = randomBox(rng, 22.0, 6.0);
      hash.query(q, got);
      std::vector<std::uint32_t> want;
      for (std::uint32_t i = 0; i < n; ++i)
        if (present[i] && boxes[i].overlaps(q)) want.push_back(i);
      ASSERT_EQ(got, want) << "round " << round;
    }
  }
  EXPECT_EQ(hash.size(),
            static_cast<std::size_t>(std::count(present.begin(), present.end(), true)));
}

TEST(SpatialHash, NegativeCellsHashInsideTheTable) {
  SpatialHash hash(1.0, 101, 1);
  for (std::int64_t i = -5; i <= 5; ++i) EXPECT_LT(hash.bucketOf(i, -i, i * 7), 101u);
}

TEST(SpatialHash, RemoveTwiceAndContains) {
  SpatialHash hash(1.0, 11, 4);
  hash.insert(2, Aabb{{0, 0, 0}, {3, 3, 3}});
  EXPECT_TRUE(hash.contains(2));
  hash.remove(2);
  hash.remove(2);
  EXPECT_FALSE(hash.contains(2));
  EXPECT_EQ(hash.size(), 0u);
  std::vector<std::uint32_t> out;
  hash.query(Aabb{{-1, -1, -1}, {5, 5, 5}}, out);
  EXPECT_TRUE(out.empty());
}

TEST(SpatialHash, RejectsBadParameters) {
  EXPECT_THROW(SpatialHash(0.0, 10, 1), InputError);
  EXPECT_THROW(SpatialHash(1.0, 0, 1), InputError);
}

}  // namespace
}  // namespace tetdrill::core
