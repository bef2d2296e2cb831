// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: the walks that safe planning (protection.h) needs beside the erosion hook:
// the erased leaves of a hierarchy (the cavity, HierarchicalMesh::removedSubTets) and the corner
// positions of a leaf known by its lattice coordinates (fragment removal under protection).
#pragma once
#include <array>

#include "surface_walk.h"

namespace tetdrill::core::hierarchy {

// Calls fn(visit) for each erased leaf below v (a collapsed erased block is one leaf).
template <class Fn>
void walkErasedLeaves(const HierarchyState& h, const LeafVisit& v, Fn& fn) {
  const std::uint32_t s = h.pool[v.slot];
  if (!isInternal(s)) {
    if (s & kErased) fn(v);
    return;
  }
  const std::uint64_t base = h.blockBase(s);
  for (int c = 0; c < 8; ++c) walkErasedLeaves(h, childVisit(v, base, c, false), fn);
}

template <class Fn>
void forEachErasedLeaf(const HierarchyState& h, std::uint32_t r, Fn&& fn) {
  const LeafVisit v{r, r, 0, 0, 1, scheme::rootLattice(), {}};
  walkErasedLeaves(h, v, fn);
}

// Corner positions (mm) of a node of root r with lattice coordinates lat.
inline std::array<Vec3, 4> leafCorners(const HierarchyState& h, std::uint32_t r,
                                       const std::array<Lattice, 4>& lat) {
  const std::array<Vec3, 4> root = h.rootPoints(r);
  std::array<Vec3, 4> out{};
  for (int k = 0; k < 4; ++k) {
    for (int j = 0; j < 4; ++j) {
      const double w = static_cast<double>(lat[k][j]) / static_cast<double>(scheme::kLatticeOne);
      for (int d = 0; d < 3; ++d) out[k][d] += w * root[j][d];
    }
  }
  return out;
}

}  // namespace tetdrill::core::hierarchy
