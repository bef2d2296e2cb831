// SPDX-License-Identifier: AGPL-3.0-or-later
// The node pool's allocator (issue 10, core/src/huge_page_allocator.h): a large block is 2 MiB
// aligned and only its whole 2 MiB pages are advised for transparent huge pages, so the memory
// the kernel backs is never more than what was asked for; a small block comes from operator new.
// The advice is read back from the kernel (/proc/self/smaps, VmFlags "hg"); where the kernel has
// no transparent huge pages or hides smaps, that check is skipped (the alignment is not).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "huge_page_allocator.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;

struct Mapping {
  bool found = false;
  std::uintptr_t end = 0;
  bool advised = false;  // VmFlags has "hg" (MADV_HUGEPAGE)
};

// The mapping of this process that holds address `a`, from /proc/self/smaps.
Mapping mappingOf(const void* a) {
  const auto at = reinterpret_cast<std::uintptr_t>(a);
  std::ifstream in("/proc/self/smaps");
  Mapping m;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    std::uintptr_t b = 0, e = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> b >> dash >> e && dash == '-' && line.find(':') > line.find(' ')) {
      inside = at >= b && at < e;
      if (inside) {
        m.found = true;
        m.end = e;
      }
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) {
      std::istringstream flags(line.substr(8));
      for (std::string f; flags >> f;) m.advised = m.advised || f == "hg";
    }
  }
  return m;
}

bool kernelHasHugePages() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string s;
  return std::getline(in, s) && s.find("[never]") == std::string::npos;
}

TEST(HugePages18, ALargeBlockIsAlignedAndAdvisedOnlyUpToItsLastWholePage) {
  // 2 whole huge pages and 12 KiB more.
  const std::size_t n = (2 * hc::kHugePage + 12 * 1024) / sizeof(std::uint32_t);
  std::vector<std::uint32_t, hc::HugePageAllocator<std::uint32_t>> v(n);
  std::iota(v.begin(), v.end(), 0u);
  const auto p = reinterpret_cast<std::uintptr_t>(v.data());
  EXPECT_EQ(p % hc::kHugePage, 0u);
  if (!kernelHasHugePages()) GTEST_SKIP() << "no transparent huge pages in this kernel";
  const Mapping head = mappingOf(v.data());
  if (!head.found) GTEST_SKIP() << "/proc/self/smaps is not readable here";
  EXPECT_TRUE(head.advised) << "the whole pages are not advised";
  EXPECT_LE(head.end, p + 2 * hc::kHugePage) << "the advice reaches past the last whole page";
  const Mapping tail = mappingOf(v.data() + n - 1);
  ASSERT_TRUE(tail.found);
  EXPECT_FALSE(tail.advised) << "the partial last page is advised: the kernel may back 2 MiB";
  EXPECT_EQ(v[n - 1], static_cast<std::uint32_t>(n - 1));
}

TEST(HugePages18, GrowingAcrossTheThresholdKeepsTheContents) {
  // From operator new (small) to the aligned blocks (large) and back by shrink_to_fit: the two
  // are freed by their own deallocators (ASan's alloc-dealloc-mismatch would report a mix-up).
  std::vector<std::uint32_t, hc::HugePageAllocator<std::uint32_t>> v;
  std::vector<std::uint32_t> plain;
  const std::size_t n = 3 * hc::kHugePage / sizeof(std::uint32_t);
  for (std::size_t i = 0; i < n; ++i) {
    v.push_back(static_cast<std::uint32_t>(i * 2654435761u));
    plain.push_back(static_cast<std::uint32_t>(i * 2654435761u));
  }
  EXPECT_GE(v.capacity() * sizeof(std::uint32_t), 2 * hc::kHugePage);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % hc::kHugePage, 0u);
  EXPECT_TRUE(std::equal(v.begin(), v.end(), plain.begin(), plain.end()));
  v.resize(1000);
  v.shrink_to_fit();
  EXPECT_TRUE(std::equal(v.begin(), v.end(), plain.begin(), plain.begin() + 1000));
  const std::vector<std::uint32_t, hc::HugePageAllocator<std::uint32_t>> copy = v;
  EXPECT_EQ(copy, v);
}

}  // namespace
}  // namespace tetdrill
