// SPDX-License-Identifier: AGPL-3.0-or-later
// Spatial hashing of axis-aligned boxes (Teschner et al. 2003, [THM*03] in the paper's §3.2):
// every box is entered into the hash buckets of the grid cells it overlaps; a query returns the
// ids whose boxes overlap the query box. Entries are added and removed one by one, so the border
// tets can be kept up to date as erosion changes them.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

/// Axis-aligned box, mm.
struct Aabb {
  Vec3 lo{};
  Vec3 hi{};
  [[nodiscard]] bool overlaps(const Aabb& o) const {
    return lo[0] <= o.hi[0] && o.lo[0] <= hi[0] && lo[1] <= o.hi[1] && o.lo[1] <= hi[1] &&
           lo[2] <= o.hi[2] && o.lo[2] <= hi[2];
  }
};

/// Hash of boxes keyed by a dense id (a root tet index) in [0, capacity).
class SpatialHash {
 public:
  /// cellSize: grid spacing in mm (Teschner: about the average primitive size); tableSize: number
  /// of buckets (a prime is best). Throws InputError on a non-positive cell size or table size.
  SpatialHash(double cellSize, std::size_t tableSize, std::uint32_t capacity);

  /// Inserts or replaces the box of `id`.
  void insert(std::uint32_t id, const Aabb& box);
  /// Removes `id` (no-op when absent).
  void remove(std::uint32_t id);
  [[nodiscard]] bool contains(std::uint32_t id) const;
  [[nodiscard]] std::size_t size() const { return count_; }

  /// Appends to `out` (cleared first) the ids whose boxes overlap `box`, sorted, each once.
  /// Not thread-safe (uses internal mark stamps), like every other method.
  void query(const Aabb& box, std::vector<std::uint32_t>& out) const;

  /// The hash function of [THM*03]: (i*73856093 xor j*19349663 xor k*83492791) mod tableSize.
  [[nodiscard]] std::size_t bucketOf(std::int64_t i, std::int64_t j, std::int64_t k) const;
  [[nodiscard]] double cellSize() const { return cellSize_; }

 private:
  [[nodiscard]] std::array<std::int64_t, 3> cellOf(const Vec3& p) const;

  double cellSize_;
  std::vector<std::vector<std::uint32_t>> buckets_;
  std::vector<Aabb> boxes_;
  std::vector<std::uint8_t> present_;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t currentStamp_ = 0;
  std::size_t count_ = 0;
};

}  // namespace tetdrill::core
