// SPDX-License-Identifier: AGPL-3.0-or-later
// What the Erase and Refine rules write to a hierarchy state, for tests that run a fast rule and
// its reference on copies of the same state and compare (test_erase13_rules.cpp,
// test_erase20_limit_child.cpp).
#pragma once
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "hierarchy_state.h"

namespace tetdrill::test {

/// The pool, free list, planes, live volume and changed cells (per changed root, sorted).
struct RuleWrites {
  core::hierarchy::StateVector pool;
  std::vector<std::uint32_t> freeBlocks;
  core::hierarchy::StateVector planes;
  std::vector<std::uint64_t> liveUnits;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> changed;
  bool operator==(const RuleWrites& o) const {
    return pool == o.pool && freeBlocks == o.freeBlocks && planes == o.planes &&
           liveUnits == o.liveUnits && changed == o.changed;
  }
};

inline RuleWrites ruleWrites(const core::hierarchy::HierarchyState& h) {
  RuleWrites w{h.pool, h.freeBlocks, h.planes, h.liveUnits, {}};
  std::vector<std::uint32_t> roots = h.changed;
  std::sort(roots.begin(), roots.end());
  for (const std::uint32_t r : roots) w.changed.emplace_back(r, h.changedCellBits[r]);
  return w;
}

/// Puts back what ruleWrites took (and forgets the changed roots).
inline void restoreWrites(core::hierarchy::HierarchyState& h, const RuleWrites& w) {
  h.pool = w.pool;
  h.freeBlocks = w.freeBlocks;
  h.planes = w.planes;
  h.liveUnits = w.liveUnits;
  h.clearChanged();
}

}  // namespace tetdrill::test
