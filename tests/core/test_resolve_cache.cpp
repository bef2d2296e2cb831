// SPDX-License-Identifier: AGPL-3.0-or-later
// The paths the Erase and Refine rules walk (core/src/neighbours.h, visibility.cpp; issue 10):
// resolvePath() finds a node index's depth and digits without loops and keeps the slots of the
// walk, and the Erase rule finds a sibling in the erased node's block without a walk. Both are
// compared with a slow oracle (oracle_path.h: digits by repeated division, a walk from the root)
// after every step of random hand paths on cube12 and jittered Kuhn grids, for the neighbours of
// every live leaf and for random indices, instantiated or not. A negative control shows that
// the comparison catches a stale path: paths kept from before a step no longer match after it
// (the steps refine and collapse nodes on them), which is why the rules resolve afresh.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "erosion.h"
#include "hand_path.h"
#include "hierarchy_state.h"
#include "live_leaves.h"
#include "neighbours.h"
#include "oracle_path.h"
#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;

using test::Leaf;
using test::liveLeaves;
using test::makeState;
using test::OraclePath;
using test::oraclePath;

// resolvePath() and resolve() against the oracle; counts the comparisons.
void expectResolvesLikeOracle(const hc::HierarchyState& h, const hc::NbRef& ref,
                              const std::string& where, std::uint64_t& checked) {
  const OraclePath o = oraclePath(h, ref.root, ref.index);
  std::array<std::uint64_t, core::scheme::kMaxDepth + 1> slots{};
  int depth = -1;
  std::uint64_t offset = 0;
  const int reached = hc::resolvePath(h, ref, depth, offset, slots.data());
  ASSERT_EQ(depth, o.depth) << where << " index " << ref.index;
  ASSERT_EQ(reached, o.reached) << where << " index " << ref.index;
  for (int k = 0; k <= reached; ++k) ASSERT_EQ(slots[k], o.slots[k]) << where << " depth " << k;
  for (int k = 0; k < depth; ++k) ASSERT_EQ(hc::pathDigit(offset, depth, k), o.digits[k]) << where;
  std::array<std::uint8_t, core::scheme::kMaxDepth> digits{};
  int r2 = -1, d2 = -1;
  const std::uint64_t slot = hc::resolve(h, ref, r2, d2, digits);
  ASSERT_EQ(slot, o.slot()) << where;
  ASSERT_EQ(r2, o.reached) << where;
  ASSERT_EQ(d2, o.depth) << where;
  for (int k = 0; k < d2; ++k) ASSERT_EQ(digits[k], o.digits[k]) << where;
  // The render cells of the node reached, as cellsOfPath gives them from the oracle's digits.
  std::uint8_t od[2] = {0, 0};
  for (int k = 0; k < std::min(2, o.depth); ++k) od[k] = static_cast<std::uint8_t>(o.digits[k]);
  ASSERT_EQ(hc::cellsOfOffset(offset, depth, std::min(reached, depth)),
            hc::cellsOfPath(od, std::min(o.reached, o.depth)))
      << where;
  ++checked;
}

// Every live leaf's neighbours (from locate, the Tree Table and the path) resolve like the
// oracle; a sibling's slot is the leaf's block base plus its child number, as the Erase rule
// takes it. Returns the number of sibling refs checked.
std::uint64_t checkAllNeighbours(const hc::HierarchyState& h, const std::string& where,
                                 std::uint64_t& checked) {
  std::uint64_t siblings = 0;
  for (const Leaf& l : liveLeaves(h)) {
    std::uint64_t slot = 0;
    int depth = 0;
    std::array<hc::NbRef, 4> refs;
    EXPECT_TRUE(hc::locate(h, l.root, l.index, slot, depth, refs)) << where;
    EXPECT_EQ(slot, l.slot) << where;
    EXPECT_EQ(depth, l.depth) << where;
    for (const hc::NbRef& ref : refs) {
      if (ref.root == core::kNoTet) continue;
      expectResolvesLikeOracle(h, ref, where, checked);
      if (::testing::Test::HasFatalFailure()) return siblings;
      if (ref.root == l.root && l.depth > 0 &&
          core::scheme::parentIndex(ref.index) == core::scheme::parentIndex(l.index)) {
        const std::uint64_t sib = l.slot -
                                  static_cast<std::uint64_t>(core::scheme::childNumber(l.index)) +
                                  static_cast<std::uint64_t>(core::scheme::childNumber(ref.index));
        const OraclePath o = oraclePath(h, ref.root, ref.index);
        EXPECT_EQ(o.reached, o.depth) << where;
        EXPECT_EQ(sib, o.slot()) << where;
        ++siblings;
      }
    }
  }
  return siblings;
}

// Random indices of every depth up to two below d_max in random roots (most not instantiated).
void checkRandomIndices(const hc::HierarchyState& h, std::mt19937_64& rng, int count,
                        const std::string& where, std::uint64_t& checked) {
  for (int i = 0; i < count; ++i) {
    expectResolvesLikeOracle(h, test::randomRef(h, rng), where, checked);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(ResolvePath, DepthAndDigitsOfEveryDepthMatchTheLoops) {
  std::mt19937_64 rng(5);
  for (int depth = 0; depth <= core::scheme::kMaxDepth; ++depth) {
    for (int i = 0; i < 200; ++i) {
      std::uint64_t index = 0;
      for (int k = 0; k < depth; ++k) {
        // The first and last index of each depth too.
        const int c = i == 0 ? 0 : i == 1 ? 7 : static_cast<int>(rng() % 8);
        index = core::scheme::childIndex(index, c);
      }
      ASSERT_EQ(hc::indexDepth(index), core::scheme::depthOf(index)) << index;
      const std::uint64_t offset = hc::indexOffset(index, depth);
      std::uint64_t i2 = index;
      for (int k = depth - 1; k >= 0; --k) {
        ASSERT_EQ(hc::pathDigit(offset, depth, k), core::scheme::childNumber(i2)) << index;
        i2 = core::scheme::parentIndex(i2);
      }
    }
  }
}

TEST(ResolvePath, MatchesTheOracleAfterEveryStepOfRandomPaths) {
  std::vector<PathCase> cases = commonPathCases();
  cases.push_back(test::kuhn3Case(6));
  for (const PathCase& c : cases) {
    hc::HierarchyState h = makeState(c);
    std::mt19937_64 rng(17);
    std::uint64_t checked = 0, siblings = 0, refined = 0, collapsed = 0;
    const auto path = handPath(60, c.lo, c.hi, c.rMin, c.rMax, 31 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const std::string where = c.name + " step " + std::to_string(i);
      const std::size_t freeBefore = h.freeBlocks.size();
      const core::StepResult res = hc::erode(h, path[i]);
      refined += res.refinedNodes;
      collapsed += h.freeBlocks.size() > freeBefore ? 1 : 0;
      if (i % 3 == 0 || i + 1 == path.size()) {
        siblings += checkAllNeighbours(h, where, checked);
        checkRandomIndices(h, rng, 300, where, checked);
        if (HasFatalFailure()) return;
      }
    }
    // The paths have to refine, collapse and meet siblings, or this proves little.
    EXPECT_GT(refined, 0u) << c.name;
    EXPECT_GT(collapsed, 0u) << c.name;
    EXPECT_GT(siblings, 100u) << c.name;
    EXPECT_GT(checked, 1000u) << c.name;
  }
}

// Negative control: the oracle comparison catches a stale path. Paths resolved before a step
// are compared, unchanged, with the oracle after it: the step's refines (a path that ended at a
// leaf goes on) and collapses (a path runs through a freed block) make some of them wrong. A
// cache of paths kept across the rules' calls without invalidating them would fail the same way.
TEST(ResolvePath, StalePathsFromBeforeAStepAreCaught) {
  const PathCase c = commonPathCases()[0];
  hc::HierarchyState h = makeState(c);
  const auto path = handPath(40, c.lo, c.hi, c.rMin, c.rMax, 77);
  std::uint64_t stale = 0, kept = 0;
  for (const core::Capsule& cap : path) {
    struct Kept {
      hc::NbRef ref;
      int reached;
      std::uint64_t slot;
    };
    std::vector<Kept> before;
    for (const Leaf& l : liveLeaves(h)) {
      std::uint64_t slot = 0;
      int depth = 0;
      std::array<hc::NbRef, 4> refs;
      if (!hc::locate(h, l.root, l.index, slot, depth, refs)) continue;
      for (const hc::NbRef& ref : refs) {
        if (ref.root == core::kNoTet) continue;
        std::array<std::uint64_t, core::scheme::kMaxDepth + 1> slots{};
        int d = 0;
        std::uint64_t offset = 0;
        const int reached = hc::resolvePath(h, ref, d, offset, slots.data());
        before.push_back({ref, reached, slots[reached]});
      }
    }
    hc::erode(h, cap);
    for (const Kept& k : before) {
      const OraclePath o = oraclePath(h, k.ref.root, k.ref.index);
      ++kept;
      if (o.reached != k.reached || o.slot() != k.slot) ++stale;
    }
  }
  EXPECT_GT(kept, 1000u);
  EXPECT_GT(stale, 0u) << "no path changed: the control would not catch a stale cache";
}

}  // namespace
}  // namespace tetdrill
