// SPDX-License-Identifier: AGPL-3.0-or-later
#include "surface_arena.h"

#include <algorithm>
#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tetdrill::render {

namespace {

std::size_t roundUp(std::size_t bytes) {
  const std::size_t b = HugePageResource::kBlock;
  return (bytes + b - 1) / b * b;
}

}  // namespace

#if defined(__linux__)

void* HugePageResource::do_allocate(std::size_t bytes, std::size_t alignment) {
  // A pool asks for blocks aligned to their size (a 4 MiB block on a 4 MiB boundary).
  const std::size_t align = std::max(alignment, kBlock);
  if ((align & (align - 1)) != 0) throw std::bad_alloc();
  const std::size_t size = roundUp(bytes);
  // Mapped `align` larger, then trimmed to an aligned range (a huge page needs 2 MiB).
  void* raw =
      mmap(nullptr, size + align, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (start + align - 1) / align * align;
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t end = start + size + align;
  if (end > aligned + size) munmap(reinterpret_cast<void*>(aligned + size), end - aligned - size);
  void* p = reinterpret_cast<void*>(aligned);
#if defined(MADV_HUGEPAGE)
  madvise(p, size, MADV_HUGEPAGE);  // advice only: refused (THP off), the pages stay small
#endif
  return p;
}

void HugePageResource::do_deallocate(void* p, std::size_t bytes, std::size_t /*alignment*/) {
  munmap(p, roundUp(bytes));
}

#else

void* HugePageResource::do_allocate(std::size_t bytes, std::size_t alignment) {
  return ::operator new (roundUp(bytes), std::align_val_t{std::max(alignment, alignof(double))});
}

void HugePageResource::do_deallocate(void* p, std::size_t bytes, std::size_t alignment) {
  ::operator delete (p, roundUp(bytes), std::align_val_t{std::max(alignment, alignof(double))});
}

#endif

namespace {

std::pmr::pool_options poolOptions() {
  std::pmr::pool_options o;
  o.largest_required_pool_block = std::size_t{4} << 20;  // larger: straight from the bump
  return o;
}

}  // namespace

SurfaceArena::SurfaceArena()
    : bump_(HugePageResource::kBlock, &pages_), pool_(poolOptions(), &bump_) {}

void SurfaceArena::release() {
  pool_.release();
  bump_.release();
}

}  // namespace tetdrill::render
