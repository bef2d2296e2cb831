// SPDX-License-Identifier: AGPL-3.0-or-later
// The plane skip of the plain step (issue 10, doc/02-erosion.md, "Cached separating planes"): a
// node whose cached plane still separates what it holds from the tool is not visited. The result
// must be byte for byte that of the walk without it (ErosionParams::planeSkip = false) and of the
// full reference walk (incremental = false): every StepResult, the saved session bytes, the
// surface and the counters, on hand-like paths (reversals, zig-zags over the cavity, stops and
// restarts, radius changes, jumps, 10 um steps at the limit), long paths, with budget steps,
// fragment removal, a load and thread changes in between. A deliberately unsafe plane (the test
// hook's slack, 0.05 mm and 5 um) must fail the same comparison.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "hand_path.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill {
namespace {

using oracle::Vec3;

// Whether two engines are in the same state (node states, surface, counters).
bool sameState(const core::HierarchicalMesh& a, const core::HierarchicalMesh& b) {
  if (saved(a) != saved(b)) return false;
  const core::SurfaceMesh sa = a.visibleSurface();
  const core::SurfaceMesh sb = b.visibleSurface();
  const core::HierarchyStats ta = a.stats(), tb = b.stats();
  return sa.points == sb.points && sa.triangles == sb.triangles && sa.rootId == sb.rootId &&
         ta.nodes == tb.nodes && ta.liveLeaves == tb.liveLeaves &&
         ta.visibleFaces == tb.visibleFaces && a.remainingVolumeMm3() == b.remainingVolumeMm3();
}

bool sameStep(const core::StepResult& a, const core::StepResult& b) {
  return a.changedRoots == b.changedRoots && a.changedCells == b.changedCells &&
         a.removedVolumeMm3 == b.removedVolumeMm3 && a.erasedNodes == b.erasedNodes &&
         a.refinedNodes == b.refinedNodes && a.protectedLeaves == b.protectedLeaves;
}

// Three engines on the same path: with the plane skip, without it, and the full walk.
struct Trio {
  core::HierarchicalMesh kin, plain, full;
  std::uint64_t visitedKin = 0, visitedPlain = 0, visitedFull = 0;
  Trio(const core::TetMesh& mesh, core::ErosionParams p, double slack = 0.0)
      : kin(make(mesh, p, true, true, slack)),
        plain(make(mesh, p, true, false, 0.0)),
        full(make(mesh, p, false, false, 0.0)) {}
  static core::HierarchicalMesh make(const core::TetMesh& mesh, core::ErosionParams p, bool inc,
                                     bool planes, double slack) {
    p.incremental = inc;
    p.planeSkip = planes;
    p.planeTestSlackMm = slack;
    return core::HierarchicalMesh(mesh, p);
  }
  // Erodes the path on all three; returns the first step (or state check) where the plane-skip
  // engine differs, or -1. The states are compared every `every` steps and at the end.
  int run(const std::vector<core::Capsule>& path, int every) {
    for (std::size_t i = 0; i < path.size(); ++i) {
      const core::StepResult a = kin.erode(path[i]);
      const core::StepResult b = plain.erode(path[i]);
      const core::StepResult c = full.erode(path[i]);
      EXPECT_TRUE(sameStep(b, c)) << "the sweep skip alone differs at step " << i;
      EXPECT_LE(a.visitedNodes, c.visitedNodes) << "step " << i;
      visitedKin += a.visitedNodes;
      visitedPlain += b.visitedNodes;
      visitedFull += c.visitedNodes;
      if (!sameStep(a, c)) return static_cast<int>(i);
      if (((i + 1) % static_cast<std::size_t>(every) == 0 || i + 1 == path.size()) &&
          !sameState(kin, full)) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }
};

TEST(PlaneSkip, HandPathsMatchWithoutItAndTheFullWalk) {
  for (const PathCase& c : commonPathCases()) {
    for (std::uint32_t seed : {21u, 22u, 23u}) {
      Trio t(c.mesh, c.params);
      const auto path = handPath(200, c.lo, c.hi, c.rMin, c.rMax, seed + 100 * c.params.dMax);
      EXPECT_EQ(t.run(path, 20), -1) << c.name << " seed " << seed;
      EXPECT_TRUE(sameState(t.plain, t.full)) << c.name;
      // The skip has to engage, or this test proves nothing about it.
      EXPECT_LT(t.visitedKin, t.visitedPlain) << c.name << " seed " << seed;
    }
  }
}

// The bench's regime: 10 um steps at the limit, straight, reversed, zig-zagging over the own
// groove, stopped, with radius changes and a jump; on 1 and on 2 threads.
std::vector<core::Capsule> slowPath() {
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
  move({0.01, 0.0, -0.001}, 200);
  move({-0.01, 0.0, 0.0}, 60);
  for (int z = 0; z < 4; ++z) move({0.004, z % 2 ? 0.012 : -0.012, 0.0}, 25);
  for (int k = 0; k < 5; ++k) path.push_back({pos, pos, r});
  r = 1.15;
  move({0.0, 0.01, -0.002}, 40);
  r = 0.85;
  move({0.008, -0.006, 0.0}, 40);
  pos = {2.0, 2.0, 4.6};
  path.push_back({pos, pos, r});
  move({-0.01, -0.004, -0.001}, 80);
  return path;
}

TEST(PlaneSkip, SlowStrokesAtTheLimitMatchOnOneAndTwoThreads) {
  for (int threads : {1, 2}) {
    core::ErosionParams p;
    p.dMax = 5;
    p.threads = threads;
    Trio t(core::makeCube12(10.0), p);
    EXPECT_EQ(t.run(slowPath(), 25), -1) << threads << " threads";
    // At 10 um per step most of the front is still far from the burr: the skip decides it.
    EXPECT_LT(t.visitedKin, t.visitedPlain * 3 / 4) << threads << " threads";
  }
}

// Long jumping paths; budget steps, fragment removal, a thread change and a load in between
// forget the planes, which must be noticed.
TEST(PlaneSkip, LongPathsBudgetFragmentsLoadAndThreadsMatch) {
  const PathCase c = commonPathCases()[0];
  Trio t(c.mesh, c.params);
  const auto path = handPath(800, c.lo, c.hi, c.rMin, c.rMax, 4242);
  for (int part = 0; part < 4; ++part) {
    const std::vector<core::Capsule> piece(path.begin() + 200 * part,
                                           path.begin() + 200 * part + 200);
    ASSERT_EQ(t.run(piece, 25), -1) << "part " << part;
    core::ErosionBudget b1, b2, b3;
    b1.energyJ = b2.energyJ = b3.energyJ = 0.02;
    const core::StepResult a = t.kin.erode(piece.back(), b1);
    (void)t.plain.erode(piece.back(), b2);
    const core::StepResult f = t.full.erode(piece.back(), b3);
    EXPECT_TRUE(sameStep(a, f)) << "budget step " << part;
    core::StepResult fa, fb, fc;
    (void)t.kin.fragments(0.5, &fa);
    (void)t.plain.fragments(0.5, &fb);
    (void)t.full.fragments(0.5, &fc);
    EXPECT_TRUE(sameStep(fa, fc)) << "fragments " << part;
    ASSERT_TRUE(sameState(t.kin, t.full)) << "after budget and fragments " << part;
    t.kin.setThreads(part % 2 ? 1 : 3);
  }
  std::istringstream is(saved(t.kin));
  t.kin = core::HierarchicalMesh::load(is);
  EXPECT_EQ(t.run(handPath(60, c.lo, c.hi, c.rMin, c.rMax, 99), 10), -1) << "loaded";
}

// Negative control: a plane 0.05 mm or 5 um beyond the proven level skips nodes the tool does
// reach, and the comparison must see it (in the slow regime and on hand paths).
TEST(PlaneSkip, AnUnsafePlaneIsCaught) {
  core::ErosionParams p;
  p.dMax = 5;
  for (double slack : {0.05, 0.005}) {
    Trio slow(core::makeCube12(10.0), p, slack);
    EXPECT_NE(slow.run(slowPath(), 25), -1) << slack;
  }
  const PathCase c = commonPathCases()[0];
  Trio hand(c.mesh, c.params, 0.05);
  EXPECT_NE(hand.run(handPath(200, c.lo, c.hi, c.rMin, c.rMax, 21 + 400), 20), -1);
}

}  // namespace
}  // namespace tetdrill
