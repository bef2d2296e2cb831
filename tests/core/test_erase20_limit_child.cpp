// SPDX-License-Identifier: AGPL-3.0-or-later
// Session 20's erasure of a limit leaf (core/src/visibility.cpp, eraseLimitChild; issue 10): the
// walk erases the live leaf children at d_max of one node with that node's neighbours, walking
// the path to the node's neighbour across each of its faces once for all the children's erasures
// (ParentNeighbourPaths) instead of the path to each child's neighbour. Against the Erase rule as
// it was before session 13 (eraseLeafFacesReference: each child's neighbours found by locate()
// through the Tree Table, each neighbour's path walked from its root, the depth from the index)
// on the faces eraseRuleFaces gives, for random subsets of the live leaf children of random nodes
// after the steps of random hand paths on cube12, a jittered Kuhn grid and a finer Kuhn grid,
// erased in child order: they must write the same pool, free list, planes, live volume and
// changed cells. The parallel step's kTakeChild ops run the same function in its apply pass
// (test_parallel_erosion.cpp compares their states with the serial walk's).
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
#include "rule_writes.h"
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

// The cases whose limit is d_max alone (the walk's limit-parent visit needs a_min off).
std::vector<PathCase> cases() {
  std::vector<PathCase> out;
  for (PathCase& c : commonPathCases()) {
    if (c.params.aMin <= 0.0) out.push_back(std::move(c));
  }
  out.push_back(test::kuhn3Case(5));
  return out;
}

// A node whose children are at d_max, with the children to erase (live leaves, child order).
struct LimitParent {
  std::uint32_t root;
  std::uint64_t slot, index;
  int depth;
  std::vector<int> children;
};

TEST(Erase20LimitChild, WritesWhatTheReferenceRuleWrites) {
  for (const PathCase& c : cases()) {
    hc::HierarchyState h = makeState(c);
    const int dMax = c.params.dMax;
    std::mt19937_64 rng(53 + static_cast<std::uint64_t>(dMax));
    std::uint64_t compared = 0, erased = 0, sharedPaths = 0, coarser = 0;
    const auto path = handPath(45, c.lo, c.hi, c.rMin, c.rMax, 611 + dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      if (i % 5 != 4) continue;
      // The parents of the live leaves at d_max, each once.
      std::vector<std::pair<std::uint32_t, std::uint64_t>> parents;
      for (const Leaf& l : liveLeaves(h)) {
        if (l.depth == dMax) parents.emplace_back(l.root, core::scheme::parentIndex(l.index));
      }
      std::sort(parents.begin(), parents.end());
      parents.erase(std::unique(parents.begin(), parents.end()), parents.end());
      for (int k = 0; k < 40 && !parents.empty(); ++k) {
        const auto [root, pIndex] = parents[rng() % parents.size()];
        LimitParent lp{root, 0, pIndex, 0, {}};
        std::array<hc::NbRef, 4> pRefs;
        ASSERT_TRUE(hc::locate(h, root, pIndex, lp.slot, lp.depth, pRefs));
        ASSERT_TRUE(hc::isInternal(h.pool[lp.slot]));
        const std::uint64_t base = h.blockBase(h.pool[lp.slot]);
        // A random nonempty subset of the live leaf children (all of them every fourth time).
        for (int ch = 0; ch < 8; ++ch) {
          if (hc::isLiveLeaf(h.pool[base + ch]) && (k % 4 == 0 || rng() % 2 == 0)) {
            lp.children.push_back(ch);
          }
        }
        if (lp.children.empty()) continue;
        // How often the faces of two erased children share a parent face's path, and how often a
        // coarser leaf covers the neighbour (the rule's other branch).
        std::array<int, 4> uses{};
        for (const int ch : lp.children) {
          const std::uint32_t faces = ~h.pool[base + ch] & hc::kVisMask;
          for (int f = 0; f < 4; ++f) {
            const int g = hc::kTab.childFace[ch][f].parentFace;
            if ((faces & (1u << f)) && g >= 0 && pRefs[g].root != core::kNoTet) ++uses[g];
          }
        }
        for (int g = 0; g < 4; ++g) {
          sharedPaths += uses[g] > 1;
          if (uses[g] == 0) continue;
          std::array<std::uint64_t, hc::kMaxDepth + 1> slots{};
          int d = 0;
          std::uint64_t offset = 0;
          coarser += hc::resolvePath(h, pRefs[g], d, offset, slots.data()) < d;
        }
        const Written before = ruleWrites(h);
        const auto restore = [&] { restoreWrites(h, before); };
        restore();
        hc::ParentNeighbourPaths paths;
        for (const int ch : lp.children) {
          hc::eraseLimitChild(h, root, base + ch, core::scheme::childIndex(pIndex, ch), dMax, pRefs,
                              ch, paths);
        }
        const Written fast = ruleWrites(h);
        restore();
        for (const int ch : lp.children) {
          const std::uint64_t index = core::scheme::childIndex(pIndex, ch);
          std::uint64_t slot = 0;
          int depth = 0;
          std::array<hc::NbRef, 4> refs;
          ASSERT_TRUE(hc::locate(h, root, index, slot, depth, refs));
          ASSERT_EQ(slot, base + ch);
          ASSERT_EQ(depth, dMax);
          hc::eraseLeafFacesReference(h, root, slot, index, depth, refs,
                                      hc::eraseRuleFaces(h.pool[slot], depth, dMax));
        }
        const Written slow = ruleWrites(h);
        restore();
        ASSERT_TRUE(fast == slow) << c.name << " step " << i << " root " << root << " node "
                                  << pIndex << ", " << lp.children.size() << " children";
        ASSERT_FALSE(fast.pool == before.pool) << "nothing was erased";
        ++compared;
        erased += lp.children.size();
      }
    }
    EXPECT_GT(compared, 150u) << c.name;
    EXPECT_GT(erased, 2 * compared) << c.name;
    EXPECT_GT(sharedPaths, 50u) << c.name << ": no path was walked once for two children";
    EXPECT_GT(coarser, 10u) << c.name << ": a coarser neighbour was hardly met";
  }
}

}  // namespace
}  // namespace tetdrill
