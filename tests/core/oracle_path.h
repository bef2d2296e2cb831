// SPDX-License-Identifier: AGPL-3.0-or-later
// The slow reference for the path from a root to a node index, and the random refs, case and
// state the path tests (test_resolve_cache, test_surface_walk_resolve, test_erase_faces) use. The
// oracle is written apart from core/src/neighbours.h on purpose: the digits by repeated
// division, then a walk from the root on the pool's state bits; it calls none of the walks
// (resolve, resolvePath, resolveSlot) that it checks.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "hand_path.h"
#include "hierarchy_state.h"
#include "oracle_geometry.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/tree_table.h"

namespace tetdrill::test {

/// The path to node `index` of a root, as far as it is instantiated.
struct OraclePath {
  int depth = 0;                     ///< the depth of index
  int reached = 0;                   ///< the depth of the last instantiated node on the path
  std::vector<int> digits;           ///< digits[k]: the child number taken below depth k
  std::vector<std::uint64_t> slots;  ///< slots[k]: the node at depth k, k <= reached
  /// The slot of the node reached (index's own, or a leaf above it).
  [[nodiscard]] std::uint64_t slot() const { return slots.back(); }
};

inline OraclePath oraclePath(const core::hierarchy::HierarchyState& h, std::uint32_t root,
                             std::uint64_t index) {
  namespace hc = core::hierarchy;
  OraclePath p;
  for (std::uint64_t i = index; i > 0; i = (i - 1) / 8)
    p.digits.insert(p.digits.begin(), static_cast<int>((i - 1) % 8));
  p.depth = static_cast<int>(p.digits.size());
  std::uint64_t slot = root;
  p.slots.push_back(slot);
  for (int k = 0; k < p.depth; ++k) {
    const std::uint32_t s = h.pool[slot];
    if (!(s & hc::kInternal)) break;
    slot = h.nRoots() + 8 * std::uint64_t{s & hc::kBlockMask} +
           static_cast<std::uint64_t>(p.digits[static_cast<std::size_t>(k)]);
    p.slots.push_back(slot);
    p.reached = k + 1;
  }
  return p;
}

/// A ref to a random node: a random root, a random index of depth 0 to d_max + 2 (most of
/// them not instantiated), for the path tests' random indices.
inline core::hierarchy::NbRef randomRef(const core::hierarchy::HierarchyState& h,
                                        std::mt19937_64& rng) {
  core::hierarchy::NbRef ref;
  ref.root = static_cast<std::uint32_t>(rng() % h.nRoots());
  const int depth = static_cast<int>(rng() % static_cast<std::uint64_t>(h.params.dMax + 3));
  std::uint64_t index = 0;
  for (int k = 0; k < depth; ++k)
    index = core::scheme::childIndex(index, static_cast<int>(rng() % 8));
  ref.index = index;
  return ref;
}

/// A jittered Kuhn grid of 3 x 3 x 3 cubes of 1 mm at `dMax`, 0.2-0.6 mm burrs: the case each
/// path test adds after commonPathCases().
inline PathCase kuhn3Case(int dMax) {
  core::ErosionParams p;
  p.dMax = dMax;
  return {"kuhn3_d" + std::to_string(dMax),
          oracle::makeJitteredKuhnMesh(3, 3, 3, 1.0, {0, 0, 0}, 0.25, 9),
          {0, 0, 0},
          {3, 3, 3},
          p,
          0.2,
          0.6};
}

/// A fresh hierarchy of the case's mesh and parameters.
inline core::hierarchy::HierarchyState makeState(const PathCase& c) {
  core::hierarchy::HierarchyState h;
  h.mesh = c.mesh;
  h.params = c.params;
  h.treeTable = core::TreeTable::shared(c.params.treeTableDepth);
  h.init();
  return h;
}

}  // namespace tetdrill::test
