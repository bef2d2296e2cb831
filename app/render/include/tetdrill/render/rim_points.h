// SPDX-License-Identifier: AGPL-3.0-or-later
// The rim of a smooth cut on screen (issue 16): the lattice points of the original surface that a
// cut face uses, renderer-wide (SurfaceShading). smoothSurface() lets exactly those vertices
// slide within the original surface onto the rim curve; a renderer shades one triangle at a time,
// so it keeps them here, keyed by their exact position: a point shared by the extractions of
// several roots is one entry, and all of them show it at the same place.
#pragma once
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "tetdrill/core/vec3.h"

namespace tetdrill::render {

/// A hash of an exact point (-0.0 hashes as +0.0) for the renderer's per-point tables (the rim set,
/// the smooth-corner cache): three independent multiplies (not a chain of mixers: it runs for
/// every corner of every re-extracted triangle) and one xor-shift-multiply; the high half is kept,
/// which depends on every bit of the coordinates (their low mantissa bits are mostly zero).
[[gnu::always_inline]] inline std::uint32_t latticePointHash(const core::Vec3& p) {
  const double c[3] = {p[0] + 0.0, p[1] + 0.0, p[2] + 0.0};
  std::uint64_t h[3];
  std::memcpy(h, c, sizeof h);
  std::uint64_t u =
      h[0] * 0x9E3779B97F4A7C15ull + h[1] * 0xC2B2AE3D27D4EB4Full + h[2] * 0x165667B19E3779F9ull;
  u ^= u >> 29;
  u *= 0xBF58476D1CE4E5B9ull;
  return static_cast<std::uint32_t>(u >> 32);
}

/// A set of exact points (-0.0 equal to +0.0): open addressing, linear probing, at most half
/// full; entries in insertion order.
class RimPoints {
 public:
  void clear() {
    points_.clear();
    index_.clear();
  }
  [[nodiscard]] std::size_t size() const { return points_.size(); }
  [[nodiscard]] bool contains(const core::Vec3& x) const {
    if (index_.empty()) return false;
    const std::size_t mask = index_.size() - 1;
    for (std::size_t i = hash(x) & mask; index_[i] != 0; i = (i + 1) & mask) {
      const core::Vec3& q = points_[index_[i] - 1];
      if (q[0] == x[0] && q[1] == x[1] && q[2] == x[2]) return true;
    }
    return false;
  }
  /// Adds x; false when it was there.
  bool insert(const core::Vec3& x) {
    if (2 * (points_.size() + 1) > index_.size()) grow();
    const std::size_t mask = index_.size() - 1;
    std::size_t i = hash(x) & mask;
    for (; index_[i] != 0; i = (i + 1) & mask) {
      const core::Vec3& q = points_[index_[i] - 1];
      if (q[0] == x[0] && q[1] == x[1] && q[2] == x[2]) return false;
    }
    points_.push_back(x);
    index_[i] = static_cast<std::uint32_t>(points_.size());
    return true;
  }

 private:
  static std::size_t hash(const core::Vec3& x) { return latticePointHash(x); }
  void grow() {
    index_.assign(std::max<std::size_t>(64, 4 * index_.size()), 0);
    const std::size_t mask = index_.size() - 1;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      std::size_t i = hash(points_[k]) & mask;
      while (index_[i] != 0) i = (i + 1) & mask;
      index_[i] = static_cast<std::uint32_t>(k + 1);
    }
  }
  std::vector<core::Vec3> points_;
  std::vector<std::uint32_t> index_;  ///< entry + 1, 0: empty
};

}  // namespace tetdrill::render
