// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/spatial_hash.h"

#include <algorithm>
#include <cmath>

#include "tetdrill/core/error.h"

namespace tetdrill::core {

SpatialHash::SpatialHash(double cellSize, std::size_t tableSize, std::uint32_t capacity)
    : cellSize_(cellSize) {
  if (!(cellSize > 0.0) || !std::isfinite(cellSize) || tableSize == 0) {
    throw InputError("spatial hash: cell size and table size must be positive");
  }
  buckets_.resize(tableSize);
  boxes_.resize(capacity);
  present_.assign(capacity, 0);
  stamp_.assign(capacity, 0);
}

std::size_t SpatialHash::bucketOf(std::int64_t i, std::int64_t j, std::int64_t k) const {
  // [THM*03]: large primes, xor, modulo the table size. Unsigned arithmetic keeps the result
  // non-negative for negative cells.
  const std::uint64_t h = (static_cast<std::uint64_t>(i) * 73856093ull) ^
                          (static_cast<std::uint64_t>(j) * 19349663ull) ^
                          (static_cast<std::uint64_t>(k) * 83492791ull);
  return static_cast<std::size_t>(h % buckets_.size());
}

std::array<std::int64_t, 3> SpatialHash::cellOf(const Vec3& p) const {
  return {static_cast<std::int64_t>(std::floor(p[0] / cellSize_)),
          static_cast<std::int64_t>(std::floor(p[1] / cellSize_)),
          static_cast<std::int64_t>(std::floor(p[2] / cellSize_))};
}

void SpatialHash::insert(std::uint32_t id, const Aabb& box) {
  if (present_.at(id)) remove(id);
  boxes_[id] = box;
  present_[id] = 1;
  ++count_;
  const auto lo = cellOf(box.lo);
  const auto hi = cellOf(box.hi);
  for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int64_t k = lo[2]; k <= hi[2]; ++k) {
        auto& b = buckets_[bucketOf(i, j, k)];
        // Two cells of one box may hash to the same bucket: enter the id once per bucket.
        if (std::find(b.begin(), b.end(), id) == b.end()) b.push_back(id);
      }
}

void SpatialHash::remove(std::uint32_t id) {
  if (id >= present_.size() || !present_[id]) return;
  const auto lo = cellOf(boxes_[id].lo);
  const auto hi = cellOf(boxes_[id].hi);
  for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int64_t k = lo[2]; k <= hi[2]; ++k) {
        auto& b = buckets_[bucketOf(i, j, k)];
        auto it = std::find(b.begin(), b.end(), id);
        if (it != b.end()) {
          *it = b.back();
          b.pop_back();
        }
      }
  present_[id] = 0;
  --count_;
}

bool SpatialHash::contains(std::uint32_t id) const {
  return id < present_.size() && present_[id] != 0;
}

void SpatialHash::query(const Aabb& box, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (++currentStamp_ == 0) {  // wrapped: clear the marks once every 2^32 queries
    std::fill(stamp_.begin(), stamp_.end(), 0);
    currentStamp_ = 1;
  }
  const auto lo = cellOf(box.lo);
  const auto hi = cellOf(box.hi);
  for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int64_t k = lo[2]; k <= hi[2]; ++k) {
        for (std::uint32_t id : buckets_[bucketOf(i, j, k)]) {
          if (stamp_[id] == currentStamp_) continue;
          stamp_[id] = currentStamp_;
          // Buckets mix cells that collide in the hash: keep only real overlaps.
          if (boxes_[id].overlaps(box)) out.push_back(id);
        }
      }
  std::sort(out.begin(), out.end());
}

}  // namespace tetdrill::core
