// SPDX-License-Identifier: AGPL-3.0-or-later
// Session 13's shortcuts in the Refine and Erase rules (core/src/visibility.cpp; issue 10), each
// against the rule as it was before (the *Reference functions, kept for this test):
//  - refine: the child faces across visible parent faces without an internal neighbour take
//    their visible bits from a table, only those with one are visited (refineReference: every
//    child face looked up);
//  - eraseLeafFaces: the neighbour's path is walked with the erased node's depth and a table's
//    offset (eraseLeafFacesReference: resolvePath, the depth from the index), and a leaf with a
//    visible face skips the walk that sets kMayShow on its ancestors (they have it: checked
//    after every step of the paths below).
// After the steps of random hand paths on cube12, a jittered Kuhn grid and an a_min case, both
// run on copies of the same state for random live leaves (and, for the erase, random face
// masks); they must write the same pool, free list, planes, live volume and changed cells.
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
#include "oracle_geometry.h"
#include "oracle_path.h"
#include "rule_writes.h"
#include "tetdrill/core/tree_table.h"
#include "visibility.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;

using test::Leaf;
using test::liveLeaves;

using test::makeState;
using test::restoreWrites;
using test::ruleWrites;
using Written = test::RuleWrites;

std::vector<PathCase> cases() {
  std::vector<PathCase> out = commonPathCases();
  out.push_back(test::kuhn3Case(5));
  return out;
}

// Runs `fast` and `slow` on copies of h's state (h is left as it was); true when they agree.
template <class Fast, class Slow>
bool sameWrites(hc::HierarchyState& h, Fast fast, Slow slow) {
  const Written before = ruleWrites(h);
  const auto restore = [&] { restoreWrites(h, before); };
  restore();
  fast();
  const Written a = ruleWrites(h);
  restore();
  slow();
  const Written b = ruleWrites(h);
  restore();
  return a == b;
}

// Whether the neighbour across a visible face of the leaf is an internal node (refine's path
// that visits the child faces one by one).
bool hasInternalNeighbour(const hc::HierarchyState& h, std::uint64_t slot,
                          const std::array<hc::NbRef, 4>& refs) {
  for (int g = 0; g < 4; ++g) {
    if (!(h.pool[slot] & (1u << g)) || refs[g].root == core::kNoTet) continue;
    std::array<std::uint64_t, hc::kMaxDepth + 1> slots{};
    int depth = 0;
    std::uint64_t offset = 0;
    const int reached = hc::resolvePath(h, refs[g], depth, offset, slots.data());
    if (reached == depth && hc::isInternal(h.pool[slots[reached]])) return true;
  }
  return false;
}

TEST(Erase13Rules, RefineTableWritesWhatTheReferenceWrites) {
  for (const PathCase& c : cases()) {
    hc::HierarchyState h = makeState(c);
    std::mt19937_64 rng(31 + static_cast<std::uint64_t>(c.params.dMax));
    std::uint64_t compared = 0, visible = 0, internalNb = 0;
    const auto path = handPath(45, c.lo, c.hi, c.rMin, c.rMax, 307 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      if (i % 5 != 4) continue;
      const std::vector<Leaf> leaves = liveLeaves(h);
      // Leaves with a visible face, and those with an internal node across one (rare at random).
      std::vector<Leaf> shown, nextToInternal;
      for (const Leaf& l : leaves) {
        if (!(h.pool[l.slot] & hc::kVisMask)) continue;
        shown.push_back(l);
        std::uint64_t slot = 0;
        int depth = 0;
        std::array<hc::NbRef, 4> refs;
        ASSERT_TRUE(hc::locate(h, l.root, l.index, slot, depth, refs));
        if (hasInternalNeighbour(h, slot, refs)) nextToInternal.push_back(l);
      }
      for (int k = 0; k < 60; ++k) {
        const std::vector<Leaf>& from = k % 4 == 3 || shown.empty()             ? leaves
                                        : k % 4 == 2 && !nextToInternal.empty() ? nextToInternal
                                                                                : shown;
        if (from.empty()) continue;
        const Leaf l = from[rng() % from.size()];
        std::uint64_t slot = 0;
        int depth = 0;
        std::array<hc::NbRef, 4> refs;
        ASSERT_TRUE(hc::locate(h, l.root, l.index, slot, depth, refs));
        if (depth >= hc::kMaxDepth) continue;
        visible += (h.pool[slot] & hc::kVisMask) != 0;
        internalNb += hasInternalNeighbour(h, slot, refs);
        ASSERT_TRUE(sameWrites(
            h, [&] { hc::refine(h, l.root, slot, l.index, refs); },
            [&] { hc::refineReference(h, l.root, slot, l.index, refs); }))
            << c.name << " step " << i << " root " << l.root << " index " << l.index;
        ++compared;
      }
    }
    EXPECT_GT(compared, 200u) << c.name;
    EXPECT_GT(visible, 100u) << c.name;
    EXPECT_GT(internalNb, 50u) << c.name << ": the per-face visit was hardly taken";
  }
}

TEST(Erase13Rules, EraseWalkWritesWhatTheReferenceWrites) {
  for (const PathCase& c : cases()) {
    hc::HierarchyState h = makeState(c);
    std::mt19937_64 rng(37 + static_cast<std::uint64_t>(c.params.dMax));
    std::uint64_t compared = 0, coarser = 0;
    const auto path = handPath(45, c.lo, c.hi, c.rMin, c.rMax, 401 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      if (i % 5 != 4) continue;
      const std::vector<Leaf> leaves = liveLeaves(h);
      for (int k = 0; k < 60 && !leaves.empty(); ++k) {
        const Leaf l = leaves[rng() % leaves.size()];
        std::uint64_t slot = 0;
        int depth = 0;
        std::array<hc::NbRef, 4> refs;
        ASSERT_TRUE(hc::locate(h, l.root, l.index, slot, depth, refs));
        // All faces, the d_max skip's faces, or a random mask.
        const std::uint32_t faces = k % 3 == 0 ? hc::kVisMask
                                    : k % 3 == 1
                                        ? hc::eraseRuleFaces(h.pool[slot], depth, c.params.dMax)
                                        : static_cast<std::uint32_t>(rng() % 16);
        for (int f = 0; f < 4; ++f) {
          if (!(faces & (1u << f)) || refs[f].root == core::kNoTet) continue;
          std::array<std::uint64_t, hc::kMaxDepth + 1> slots{};
          int d = 0;
          std::uint64_t offset = 0;
          coarser += hc::resolvePath(h, refs[f], d, offset, slots.data()) < d;
        }
        ASSERT_TRUE(sameWrites(
            h, [&] { hc::eraseLeafFaces(h, l.root, slot, l.index, depth, refs, faces); },
            [&] { hc::eraseLeafFacesReference(h, l.root, slot, l.index, depth, refs, faces); }))
            << c.name << " step " << i << " root " << l.root << " index " << l.index;
        ++compared;
      }
    }
    EXPECT_GT(compared, 200u) << c.name;
    EXPECT_GT(coarser, 20u) << c.name << ": a coarser neighbour was hardly met";
  }
}

// The premise of eraseLeaf's skip of the ancestors' kMayShow walk: after every step, every
// internal ancestor of a live leaf with a visible face has kMayShow.
TEST(Erase13Rules, AncestorsOfAShownLeafMayShow) {
  for (const PathCase& c : cases()) {
    hc::HierarchyState h = makeState(c);
    std::uint64_t checked = 0;
    const auto path = handPath(45, c.lo, c.hi, c.rMin, c.rMax, 503 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      for (const Leaf& l : liveLeaves(h)) {
        if (!(h.pool[l.slot] & hc::kVisMask)) continue;
        std::vector<int> digits;
        for (std::uint64_t x = l.index; x > 0; x = (x - 1) / 8) {
          digits.insert(digits.begin(), static_cast<int>((x - 1) % 8));
        }
        std::uint64_t s = l.root;
        for (const int d : digits) {
          ASSERT_TRUE(hc::isInternal(h.pool[s]));
          ASSERT_NE(h.pool[s] & hc::kMayShow, 0u)
              << c.name << " step " << i << " root " << l.root << " index " << l.index;
          s = h.blockBase(h.pool[s]) + static_cast<std::uint64_t>(d);
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 1000u) << c.name;
  }
}

}  // namespace
}  // namespace tetdrill
