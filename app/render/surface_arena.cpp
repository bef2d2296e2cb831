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
  if (alignment > kBlock) throw std::bad_alloc();
  const std::size_t size = roundUp(bytes);
  // Mapped one block larger, then trimmed to a 2 MiB aligned range: a huge page needs one.
  void* raw =
      mmap(nullptr, size + kBlock, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (start + kBlock - 1) / kBlock * kBlock;
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t end = start + size + kBlock;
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
