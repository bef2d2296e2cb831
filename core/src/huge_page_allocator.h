// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: a std::allocator for the few arrays that the erosion walk reads at random
// over many megabytes (the node pool and the cached planes, hierarchy_state.h). A large block is
// aligned to 2 MiB and its whole 2 MiB pages are marked MADV_HUGEPAGE, so that the kernel backs
// them with transparent huge pages where it allows them ("madvise" or "always" in
// /sys/kernel/mm/transparent_hugepage/enabled): the box's 11 MB pool then takes 6 TLB entries
// instead of ~2,800. The partial page at the end keeps 4 KiB pages, so the memory backed is
// never more than what was asked for (stats().bytes stays true). Where the kernel gives no huge
// page, or off Linux, it is a plain aligned allocation. A hint only: the contents and every
// result are the same.
//
// tetdrill_render has its own HugePageResource (app/render/surface_arena.h) for its surface
// arena. It is not used here: it rounds every block up to whole 2 MiB pages and advises them all,
// which a pool whose capacity bytesPerNode counts must not do, and core does not link the
// renderer.
#pragma once
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tetdrill::core::hierarchy {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Whether a block of `bytes` is 2 MiB aligned and advised: when it spans at least two huge pages
// (one would waste most of its alignment on a small array). Else it comes from operator new.
inline bool onHugePages(std::size_t bytes) { return bytes >= 2 * kHugePage; }

inline void* allocateLarge(std::size_t bytes) {
  if (!onHugePages(bytes)) return ::operator new(bytes);
  void* p = nullptr;
  if (posix_memalign(&p, kHugePage, bytes) != 0) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Failure (no THP in this kernel) leaves ordinary pages: nothing to report.
  (void)madvise(p, bytes / kHugePage * kHugePage, MADV_HUGEPAGE);
#endif
  return p;
}
inline void deallocateLarge(void* p, std::size_t bytes) noexcept {
  if (!onHugePages(bytes)) {
    ::operator delete(p);
  } else {
    std::free(p);
  }
}

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>& /*other*/) noexcept {}  // rebinding
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocateLarge(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { deallocateLarge(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const HugePageAllocator<U>& /*other*/) const noexcept {
    return true;
  }
};

}  // namespace tetdrill::core::hierarchy
