// SPDX-License-Identifier: AGPL-3.0-or-later
// The live leaves of a hierarchy state, found by a plain walk of every root's tree (the core
// tests' slow reference for what the erosion left).
#pragma once
#include <cstdint>
#include <vector>

#include "hierarchy_state.h"
#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill::test {

/// A node of root `root`: its pool slot, its index in the root's subdivision and its depth.
struct Leaf {
  std::uint32_t root;
  std::uint64_t slot, index;
  int depth;
};

inline std::vector<Leaf> liveLeaves(const core::hierarchy::HierarchyState& h) {
  std::vector<Leaf> out, stack;
  for (std::uint32_t r = 0; r < h.nRoots(); ++r) stack.push_back({r, r, 0, 0});
  while (!stack.empty()) {
    const Leaf n = stack.back();
    stack.pop_back();
    const std::uint32_t s = h.pool[n.slot];
    if (core::hierarchy::isInternal(s)) {
      for (int c = 0; c < 8; ++c) {
        stack.push_back(
            {n.root, h.blockBase(s) + c, core::scheme::childIndex(n.index, c), n.depth + 1});
      }
    } else if (core::hierarchy::isLiveLeaf(s)) {
      out.push_back(n);
    }
  }
  return out;
}

}  // namespace tetdrill::test
