// SPDX-License-Identifier: AGPL-3.0-or-later
// The visible-surface walk's neighbour resolution (core/src/neighbours.h, resolveSlot; issue 16,
// the exact faces' update cost): resolveSlot() takes a face neighbour's digits from its index's
// offset instead of writing them out and reversing them as resolve() does. Both are compared with
// a slow oracle (oracle_path.h: digits by repeated division, a walk from the root) after steps of
// random hand paths on cube12 and a jittered Kuhn grid: for the neighbours of every live leaf
// and for random indices, instantiated or not. The slot reached, its depth and the index's depth
// are all emitVisible() uses.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "erosion.h"
#include "hand_path.h"
#include "hierarchy_state.h"
#include "neighbours.h"
#include "oracle_path.h"
#include "surface_walk.h"
#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;

// resolveSlot() and resolve() agree with the oracle; counts the refs checked and those whose
// walk stopped above the index (a leaf reached first).
void expectLikeOracle(const hc::HierarchyState& h, const hc::NbRef& ref, const std::string& where,
                      std::uint64_t& checked, std::uint64_t& stoppedAbove) {
  const test::OraclePath o = test::oraclePath(h, ref.root, ref.index);
  int reached = -1, depth = -1;
  const std::uint64_t slot = hc::resolveSlot(h, ref, reached, depth);
  ASSERT_EQ(slot, o.slot()) << where << " index " << ref.index;
  ASSERT_EQ(reached, o.reached) << where << " index " << ref.index;
  ASSERT_EQ(depth, o.depth) << where << " index " << ref.index;
  std::array<std::uint8_t, core::scheme::kMaxDepth> digits{};
  int r2 = -1, d2 = -1;
  ASSERT_EQ(hc::resolve(h, ref, r2, d2, digits), slot) << where;
  ASSERT_EQ(r2, reached) << where;
  ASSERT_EQ(d2, depth) << where;
  ++checked;
  if (reached < depth) ++stoppedAbove;
}

// The face neighbours of every live leaf, as the surface walk meets them (forEachLiveLeaf with
// refs), and random indices of every depth up to two below d_max in random roots.
void checkState(const hc::HierarchyState& h, std::mt19937_64& rng, const std::string& where,
                std::uint64_t& checked, std::uint64_t& stoppedAbove) {
  for (std::uint32_t r = 0; r < h.nRoots(); ++r) {
    hc::forEachLiveLeaf(h, r, true, [&](const hc::LeafVisit& v) {
      for (const hc::NbRef& ref : v.refs) {
        if (ref.root == core::kNoTet || ::testing::Test::HasFatalFailure()) continue;
        expectLikeOracle(h, ref, where, checked, stoppedAbove);
      }
    });
    if (::testing::Test::HasFatalFailure()) return;
  }
  for (int i = 0; i < 300; ++i) {
    expectLikeOracle(h, test::randomRef(h, rng), where, checked, stoppedAbove);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(SurfaceWalkResolve, ResolveSlotMatchesTheOracleAfterStepsOfRandomPaths) {
  std::vector<PathCase> cases = commonPathCases();
  cases.push_back(test::kuhn3Case(6));
  for (const PathCase& c : cases) {
    hc::HierarchyState h = test::makeState(c);
    std::mt19937_64 rng(23);
    std::uint64_t checked = 0, stoppedAbove = 0;
    const auto path = handPath(40, c.lo, c.hi, c.rMin, c.rMax, 41 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      if (i % 4 == 0 || i + 1 == path.size()) {
        checkState(h, rng, c.name + " step " + std::to_string(i), checked, stoppedAbove);
        if (HasFatalFailure()) return;
      }
    }
    // Both kinds of face the walk meets: a neighbour as deep as the leaf, and one that is a
    // coarser leaf (the walk stops above the index).
    EXPECT_GT(checked, 1000u) << c.name;
    EXPECT_GT(stoppedAbove, 50u) << c.name;
    EXPECT_GT(checked - stoppedAbove, 50u) << c.name;
  }
}

}  // namespace
}  // namespace tetdrill
