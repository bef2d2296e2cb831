// SPDX-License-Identifier: AGPL-3.0-or-later
// The Erase rule's face skip (core/src/visibility.cpp, eraseRuleFaces; issue 10): eraseLeaf runs
// the rule only on the faces where it can change something. At d_max a visible face has a single
// erased leaf (or the mesh boundary) across it, so its rule is skipped. Two checks, after the
// steps of random hand paths on cube12, a jittered Kuhn grid and an a_min case:
//  - the premise: every live leaf's visible bits, recomputed from the node states alone (a slow
//    walk from the neighbour's root, oracle_path.h, then the leaves below it on the shared face),
//    equal the pool's;
//  - the result: eraseLeaf (the skip) and eraseLeafFaces with all 4 faces (the general rule) on
//    copies of the same state write the same pool, live volume and changed roots and cells, for
//    random live leaves, most of them at d_max with a visible face.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "erosion.h"
#include "hand_path.h"
#include "hierarchy_state.h"
#include "live_leaves.h"
#include "neighbours.h"
#include "oracle_path.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "visibility.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;
namespace sc = core::scheme;

using test::Leaf;
using test::liveLeaves;
using test::makeState;

// Whether live leaves cover all of face `face` of the node in `slot` (slow: every sub-triangle).
bool coveredBelow(const hc::HierarchyState& h, std::uint64_t slot, int face) {
  const std::uint32_t s = h.pool[slot];
  if (!hc::isInternal(s)) return hc::isLiveLeaf(s);
  for (int q = 0; q < 5; ++q) {
    if (q == face) continue;
    const sc::ChildFaceRef& cf = sc::tables().childOnFace[face][q];
    if (!coveredBelow(h, h.blockBase(s) + cf.child, cf.face)) return false;
  }
  return true;
}

// The visible bits of a live leaf from the node states: face f is visible iff the region across
// it is not covered by live leaves (or f is on the mesh boundary).
std::uint32_t visibleFromStates(const hc::HierarchyState& h, const Leaf& l) {
  std::uint64_t slot = 0;
  int depth = 0;
  std::array<hc::NbRef, 4> refs;
  EXPECT_TRUE(hc::locate(h, l.root, l.index, slot, depth, refs, /*useTable=*/false));
  std::uint32_t bits = 0;
  for (int f = 0; f < 4; ++f) {
    const hc::NbRef& ref = refs[f];
    if (ref.root == core::kNoTet) {
      bits |= 1u << f;
      continue;
    }
    // The slow walk to the neighbour; a coarser leaf reached above it covers the whole region.
    const test::OraclePath o = test::oraclePath(h, ref.root, ref.index);
    const bool covered = o.reached < o.depth ? hc::isLiveLeaf(h.pool[o.slot()])
                                             : coveredBelow(h, o.slot(), ref.face);
    if (!covered) bits |= 1u << f;
  }
  return bits;
}

// What an erasure wrote: the pool, the live volume and the changed roots with their cells.
struct Written {
  hc::StateVector pool;
  std::vector<std::uint64_t> liveUnits;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> changed;
};

Written written(hc::HierarchyState& h) {
  Written w{h.pool, h.liveUnits, {}};
  std::vector<std::uint32_t> roots = h.changed;
  std::sort(roots.begin(), roots.end());
  for (const std::uint32_t r : roots) w.changed.emplace_back(r, h.changedCellBits[r]);
  return w;
}

std::vector<PathCase> cases() {
  std::vector<PathCase> out = commonPathCases();
  out.push_back(test::kuhn3Case(5));
  return out;
}

TEST(EraseFaces, VisibleBitsEqualTheNodeStatesAfterEveryStep) {
  for (const PathCase& c : cases()) {
    hc::HierarchyState h = makeState(c);
    std::uint64_t checked = 0, visibleAtLimit = 0;
    const auto path = handPath(45, c.lo, c.hi, c.rMin, c.rMax, 101 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      if (i % 4 != 3 && i + 1 != path.size()) continue;
      for (const Leaf& l : liveLeaves(h)) {
        const std::uint32_t bits = h.pool[l.slot] & hc::kVisMask;
        ASSERT_EQ(bits, visibleFromStates(h, l))
            << c.name << " step " << i << " root " << l.root << " index " << l.index;
        ++checked;
        if (l.depth >= c.params.dMax && bits) ++visibleAtLimit;
      }
    }
    EXPECT_GT(checked, 1000u) << c.name;
    EXPECT_GT(visibleAtLimit, 100u) << c.name;
  }
}

TEST(EraseFaces, SkippingFacesWritesWhatTheGeneralRuleWrites) {
  for (const PathCase& c : cases()) {
    hc::HierarchyState h = makeState(c);
    std::mt19937_64 rng(23 + static_cast<std::uint64_t>(c.params.dMax));
    std::uint64_t compared = 0, skipped = 0;
    const auto path = handPath(45, c.lo, c.hi, c.rMin, c.rMax, 211 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      if (i % 5 != 4) continue;
      const std::vector<Leaf> leaves = liveLeaves(h);
      std::vector<Leaf> limitVisible, other;
      for (const Leaf& l : leaves) {
        const bool lv = l.depth >= c.params.dMax && (h.pool[l.slot] & hc::kVisMask);
        (lv ? limitVisible : other).push_back(l);
      }
      for (int k = 0; k < 60; ++k) {
        const std::vector<Leaf>& from = k % 4 == 3 || limitVisible.empty() ? other : limitVisible;
        if (from.empty()) continue;
        const Leaf l = from[rng() % from.size()];
        std::uint64_t slot = 0;
        int depth = 0;
        std::array<hc::NbRef, 4> refs;
        ASSERT_TRUE(hc::locate(h, l.root, l.index, slot, depth, refs));
        const std::uint32_t faces = hc::eraseRuleFaces(h.pool[l.slot], depth, c.params.dMax);
        skipped += static_cast<std::uint64_t>(4 - __builtin_popcount(faces));
        const hc::StateVector pool0 = h.pool;
        const std::vector<std::uint64_t> units0 = h.liveUnits;
        h.clearChanged();
        hc::eraseLeaf(h, l.root, slot, l.index, depth, refs);
        const Written fast = written(h);
        h.pool = pool0;
        h.liveUnits = units0;
        h.clearChanged();
        hc::eraseLeafFaces(h, l.root, slot, l.index, depth, refs, hc::kVisMask);
        const Written general = written(h);
        h.pool = pool0;
        h.liveUnits = units0;
        h.clearChanged();
        ASSERT_TRUE(fast.pool == general.pool)
            << c.name << " step " << i << " root " << l.root << " index " << l.index;
        ASSERT_EQ(fast.liveUnits, general.liveUnits) << c.name;
        ASSERT_EQ(fast.changed, general.changed) << c.name << " index " << l.index;
        ++compared;
      }
    }
    EXPECT_GT(compared, 200u) << c.name;
    EXPECT_GT(skipped, 100u) << c.name << ": the skip was hardly taken";
  }
}

}  // namespace
}  // namespace tetdrill
