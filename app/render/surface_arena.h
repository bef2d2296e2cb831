// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to tetdrill_render (ChunkedSurface): the memory of a surface's per-root caches. They
// grow on every erosion step (the shaded triangles of the changed cells, the smooth corners and
// their memos), and on a 2-core VM the first touch of each new 4 KiB page costs about as much
// as shading a hundred triangles: tetdrill-render-bench counted ~100 minor page faults per
// surface update on the headsq mesh. So the caches take their memory from a pool (freed blocks
// are reused, nothing goes back to the kernel until the surface is cleared) over blocks of
// 2 MiB that the kernel may back with transparent huge pages (madvise(MADV_HUGEPAGE); where
// that is unavailable or refused, plain pages).
#pragma once
#include <cstddef>
#include <memory_resource>

namespace tetdrill::render {

/// Memory in multiples of 2 MiB, aligned to 2 MiB (or the larger power of two asked for),
/// mapped anonymously and advised for huge pages; each allocation its own mapping, unmapped when
/// deallocated.
class HugePageResource final : public std::pmr::memory_resource {
 public:
  static constexpr std::size_t kBlock = std::size_t{2} << 20;

 private:
  void* do_allocate(std::size_t bytes, std::size_t alignment) override;
  void do_deallocate(void* p, std::size_t bytes, std::size_t alignment) override;
  [[nodiscard]] bool do_is_equal(const std::pmr::memory_resource& other) const noexcept override {
    return this == &other;
  }
};

/// A pool over a bump allocator over HugePageResource, for one thread (the surface's).
/// release() returns everything: every container using resource() must be gone or empty.
class SurfaceArena {
 public:
  SurfaceArena();
  SurfaceArena(const SurfaceArena&) = delete;
  SurfaceArena& operator=(const SurfaceArena&) = delete;
  [[nodiscard]] std::pmr::memory_resource* resource() { return &pool_; }
  void release();

 private:
  HugePageResource pages_;
  std::pmr::monotonic_buffer_resource bump_;
  std::pmr::unsynchronized_pool_resource pool_;
};

}  // namespace tetdrill::render
