// SPDX-License-Identifier: AGPL-3.0-or-later
// Incremental erosion (issue 10, doc/02-erosion.md): a path eroded with the skip of what the last
// step decided gives exactly the state of the reference walk that re-tests every node
// (ErosionParams::incremental = false): the same StepResult every step, the same saved session
// bytes (every node state), the same surface and counters. Paths drawn with fixed seeds move like
// a hand: straight strokes with small steps, reversals, zig-zags over their own cavity, stops
// and restarts, radius changes and jumps.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "hand_path.h"
#include "oracle_scenarios.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill {
namespace {

using oracle::Vec3;

void expectSameState(const core::HierarchicalMesh& inc, const core::HierarchicalMesh& ref,
                     const std::string& where) {
  ASSERT_TRUE(saved(inc) == saved(ref)) << where << ": node states differ";
  const core::SurfaceMesh a = inc.visibleSurface();
  const core::SurfaceMesh b = ref.visibleSurface();
  EXPECT_EQ(a.points, b.points) << where;
  EXPECT_EQ(a.triangles, b.triangles) << where;
  EXPECT_EQ(a.rootId, b.rootId) << where;
  const core::HierarchyStats sa = inc.stats(), sb = ref.stats();
  EXPECT_EQ(sa.nodes, sb.nodes) << where;
  EXPECT_EQ(sa.liveLeaves, sb.liveLeaves) << where;
  EXPECT_EQ(sa.visibleFaces, sb.visibleFaces) << where;
  EXPECT_EQ(inc.remainingVolumeMm3(), ref.remainingVolumeMm3()) << where;
}

struct Totals {
  std::uint64_t visitedInc = 0;
  std::uint64_t visitedRef = 0;
};

// Erodes `path` on both engines, comparing every step; the full state every `every` steps.
void runBoth(core::HierarchicalMesh& inc, core::HierarchicalMesh& ref,
             const std::vector<core::Capsule>& path, int every, const std::string& name,
             Totals& tot) {
  for (std::size_t i = 0; i < path.size(); ++i) {
    const std::string where = name + " step " + std::to_string(i);
    const core::StepResult a = inc.erode(path[i]);
    const core::StepResult b = ref.erode(path[i]);
    ASSERT_EQ(a.changedRoots, b.changedRoots) << where;
    ASSERT_EQ(a.changedCells, b.changedCells) << where;
    ASSERT_EQ(a.removedVolumeMm3, b.removedVolumeMm3) << where;
    ASSERT_EQ(a.erasedNodes, b.erasedNodes) << where;
    ASSERT_EQ(a.refinedNodes, b.refinedNodes) << where;
    ASSERT_LE(a.visitedNodes, b.visitedNodes) << where;
    tot.visitedInc += a.visitedNodes;
    tot.visitedRef += b.visitedNodes;
    if ((i + 1) % static_cast<std::size_t>(every) == 0 || i + 1 == path.size()) {
      expectSameState(inc, ref, where);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

using Case = PathCase;

std::vector<Case> cases() {
  std::vector<Case> out = commonPathCases();
  core::ErosionParams p;
  p.dMax = 0;
  p.aMin = 0.0;
  out.push_back({"kuhn3_d0",
                 oracle::makeJitteredKuhnMesh(3, 3, 3, 1.0, {0, 0, 0}, 0.2, 5),
                 {0, 0, 0},
                 {3, 3, 3},
                 p,
                 0.3,
                 0.9});
  return out;
}

core::HierarchicalMesh engine(const Case& c, bool incremental) {
  core::ErosionParams p = c.params;
  p.incremental = incremental;
  return core::HierarchicalMesh(c.mesh, p);
}

TEST(IncrementalErosion, HandPathsMatchTheReferenceWalkExactly) {
  for (const Case& c : cases()) {
    for (std::uint32_t seed : {11u, 12u, 13u}) {
      core::HierarchicalMesh inc = engine(c, true);
      core::HierarchicalMesh ref = engine(c, false);
      Totals tot;
      const auto path = handPath(160, c.lo, c.hi, c.rMin, c.rMax, seed + 100 * c.params.dMax);
      runBoth(inc, ref, path, 20, c.name + " seed " + std::to_string(seed), tot);
      if (HasFatalFailure()) return;
      // The skip has to engage, or this test would prove nothing about it.
      EXPECT_LT(tot.visitedInc, tot.visitedRef) << c.name;
    }
  }
}

TEST(IncrementalErosion, LongCapsulesAndTheOracleScenariosMatch) {
  for (const oracle::Scenario& s : oracle::oracleScenarios()) {
    Case c{s.name, s.mesh, s.lo, s.hi, s.params, 0.5, 2.0};
    core::HierarchicalMesh inc = engine(c, true);
    core::HierarchicalMesh ref = engine(c, false);
    Totals tot;
    // The scenario's long random capsules, each then followed by short strokes.
    std::vector<core::Capsule> path;
    for (const core::Capsule& k : s.path) {
      path.push_back(k);
      const auto tail = handPath(12, s.lo, s.hi, 0.5, 2.0, static_cast<std::uint32_t>(path.size()));
      path.insert(path.end(), tail.begin(), tail.end());
    }
    runBoth(inc, ref, path, 10, s.name, tot);
    if (HasFatalFailure()) return;
  }
}

TEST(IncrementalErosion, BudgetStepsAndFragmentRemovalInBetweenMatch) {
  const Case c = cases()[0];
  core::HierarchicalMesh inc = engine(c, true);
  core::HierarchicalMesh ref = engine(c, false);
  Totals tot;
  const auto path = handPath(240, c.lo, c.hi, c.rMin, c.rMax, 4711);
  for (int part = 0; part < 4; ++part) {
    const std::vector<core::Capsule> piece(path.begin() + 60 * part, path.begin() + 60 * part + 60);
    runBoth(inc, ref, piece, 15, "part " + std::to_string(part), tot);
    if (HasFatalFailure()) return;
    // Erasing by index (budget, fragments) may leave blocks uncollapsed: the skip must notice.
    core::ErosionBudget ba, bb;
    ba.energyJ = bb.energyJ = 0.02;
    const core::StepResult a = inc.erode(piece.back(), ba);
    const core::StepResult b = ref.erode(piece.back(), bb);
    EXPECT_EQ(a.changedRoots, b.changedRoots);
    EXPECT_EQ(a.erasedNodes, b.erasedNodes);
    core::StepResult fa, fb;
    (void)inc.fragments(0.5, &fa);
    (void)ref.fragments(0.5, &fb);
    EXPECT_EQ(fa.changedRoots, fb.changedRoots);
    expectSameState(inc, ref, "after budget and fragments " + std::to_string(part));
  }
  // A session loaded from disk forgets the last capsule and still matches.
  std::istringstream is(saved(inc));
  core::HierarchicalMesh loaded = core::HierarchicalMesh::load(is);
  runBoth(loaded, ref, handPath(40, c.lo, c.hi, c.rMin, c.rMax, 99), 10, "loaded", tot);
}

// The bench's regime (issue 10): a burr moving a small fraction of a sub-tet per step, where the
// leaves in front of it straddle the front for many steps and the skips of the limit level
// (centroid balls) decide most of them. Straight, reversed, zig-zagging over the own groove,
// stopped, with a radius change and a jump; the whole state is compared every 25 steps.
TEST(IncrementalErosion, SlowStrokesAtTheLimitMatch) {
  core::ErosionParams p;
  p.dMax = 5;
  const Case c{"cube12_d5_slow", core::makeCube12(10.0), {-5, -5, -5}, {5, 5, 5}, p, 0.8, 1.2};
  core::HierarchicalMesh inc = engine(c, true);
  core::HierarchicalMesh ref = engine(c, false);
  std::vector<core::Capsule> path;
  Vec3 pos{-3.0, -1.0, 4.4};
  double r = 1.0;
  auto move = [&](const Vec3& d, int n) {
    for (int k = 0; k < n; ++k) {
      const Vec3 next = oracle::add(pos, d);
      path.push_back({pos, next, r});
      pos = next;
    }
  };
  move({0.01, 0.0, -0.001}, 150);  // straight, 10 um per step, slowly deeper
  move({-0.01, 0.0, 0.0}, 60);     // reversed over the own cavity
  for (int z = 0; z < 4; ++z) {    // zig-zag across the groove
    move({0.004, z % 2 ? 0.012 : -0.012, 0.0}, 25);
  }
  for (int k = 0; k < 5; ++k) path.push_back({pos, pos, r});  // stop
  r = 1.15;                                                   // radius change, restart
  move({0.0, 0.01, -0.002}, 40);
  r = 0.85;
  move({0.008, -0.006, 0.0}, 40);
  pos = {2.0, 2.0, 4.6};  // jump
  path.push_back({pos, pos, r});
  move({-0.01, -0.004, -0.001}, 60);
  Totals tot;
  runBoth(inc, ref, path, 25, c.name, tot);
  if (HasFatalFailure()) return;
  EXPECT_LT(tot.visitedInc, tot.visitedRef / 2) << "the skips should decide most of the front";
}

// Self-test: the comparison sees a difference of one step.
TEST(IncrementalErosion, SelfTestComparisonSeesADifferentPath) {
  const Case c = cases()[0];
  core::HierarchicalMesh a = engine(c, true);
  core::HierarchicalMesh b = engine(c, false);
  auto path = handPath(30, c.lo, c.hi, c.rMin, c.rMax, 5);
  for (const auto& k : path) a.erode(k);
  for (std::size_t i = 10; i < path.size(); ++i) path[i].radius *= 1.05;
  for (const auto& k : path) b.erode(k);
  EXPECT_NE(a.remainingVolumeMm3(), b.remainingVolumeMm3());
  EXPECT_TRUE(saved(a) != saved(b));
}

}  // namespace
}  // namespace tetdrill
