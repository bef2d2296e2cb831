// SPDX-License-Identifier: AGPL-3.0-or-later
// The memory of a surface's caches (app/render/surface_arena.h): 2 MiB aligned blocks that the
// kernel may back with huge pages, a pool over them that reuses freed blocks, and release().
// Label `render`.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory_resource>
#include <vector>

#include "../../app/render/surface_arena.h"

namespace tetdrill {
namespace {

using render::HugePageResource;

TEST(SurfaceArena, HugePageBlocksAre2MiBAlignedAndWritable) {
  HugePageResource pages;
  for (const std::size_t bytes : {std::size_t{1}, std::size_t{100}, HugePageResource::kBlock,
                                  HugePageResource::kBlock + 1, std::size_t{5} << 20}) {
    void* p = pages.allocate(bytes, 64);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % HugePageResource::kBlock, 0u) << bytes;
    std::memset(p, 0x5A, bytes);  // every byte asked for can be written
    EXPECT_EQ(static_cast<unsigned char*>(p)[bytes - 1], 0x5A);
    pages.deallocate(p, bytes, 64);
  }
  // A pool's large blocks ask for alignments above 2 MiB.
  void* big = pages.allocate(100, HugePageResource::kBlock * 4);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(big) % (HugePageResource::kBlock * 4), 0u);
  pages.deallocate(big, 100, HugePageResource::kBlock * 4);
  EXPECT_THROW(static_cast<void>(pages.allocate(16, std::size_t{3} << 20)), std::bad_alloc);
}

TEST(SurfaceArena, PoolReusesFreedBlocksAndReleaseEmptiesIt) {
  render::SurfaceArena arena;
  std::pmr::memory_resource* mr = arena.resource();
  void* a = mr->allocate(4096, 8);
  std::memset(a, 1, 4096);
  mr->deallocate(a, 4096, 8);
  void* b = mr->allocate(4096, 8);
  EXPECT_EQ(a, b);  // the freed block, not new memory
  mr->deallocate(b, 4096, 8);
  {
    // Containers of the caches' kinds, grown well past one 2 MiB block.
    std::pmr::vector<std::uint64_t> v(mr);
    for (std::uint64_t i = 0; i < 1'000'000; ++i) v.push_back(i * i);
    std::uint64_t sum = 0;
    for (const std::uint64_t x : v) sum += x;
    EXPECT_EQ(sum, 333332833333500000ull);  // sum of i^2, i < 10^6
  }
  arena.release();
  std::pmr::vector<float> w(arena.resource());  // usable again after release()
  w.assign(1000, 2.5f);
  EXPECT_EQ(w[999], 2.5f);
}

}  // namespace
}  // namespace tetdrill
