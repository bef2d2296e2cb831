// SPDX-License-Identifier: AGPL-3.0-or-later
// Issue 10, session 14: in a parallel step the workers plan the near roots from the front of the
// near list and thread 0 from the back, and thread 0 applies the workers' finished plans, in root
// order, while they still plan (erosion_parallel.cpp, planAndApply: a plan is applied once it and
// its root's face neighbours are planned; a worker's buffer that must grow waits while thread 0
// reads it, PlanGuard). Every step and the whole state (the saved session: every block and every
// visible bit, the free list, the memory) must be the serial walk's, with 2 and 3 threads, on
// random hand paths walked in parallel at every step (the thresholds off), also when every step
// starts with empty plan buffers so that the workers' buffers grow while thread 0 applies them.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "erosion.h"
#include "hand_path.h"
#include "oracle_scenarios.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill {
namespace {

void expectSameStep14(const core::StepResult& a, const core::StepResult& b,
                      const std::string& where) {
  EXPECT_EQ(a.changedRoots, b.changedRoots) << where;
  EXPECT_EQ(a.changedCells, b.changedCells) << where;
  EXPECT_EQ(a.removedVolumeMm3, b.removedVolumeMm3) << where;
  EXPECT_EQ(a.erasedNodes, b.erasedNodes) << where;
  EXPECT_EQ(a.refinedNodes, b.refinedNodes) << where;
  EXPECT_EQ(a.visitedNodes, b.visitedNodes) << where;
  EXPECT_EQ(a.protectedLeaves, b.protectedLeaves) << where;
}

void expectSameState14(const core::HierarchicalMesh& a, const core::HierarchicalMesh& b,
                       const std::string& where) {
  ASSERT_TRUE(saved(a) == saved(b)) << where << ": saved sessions differ";
  const core::HierarchyStats ta = a.stats(), tb = b.stats();
  EXPECT_EQ(ta.nodes, tb.nodes) << where;
  EXPECT_EQ(ta.bytes, tb.bytes) << where;
  EXPECT_EQ(a.remainingVolumeMm3(), b.remainingVolumeMm3()) << where;
  const core::SurfaceMesh sa = a.visibleSurface(), sb = b.visibleSurface();
  EXPECT_EQ(sa.triangles, sb.triangles) << where;
}

// Every step in parallel (no near-roots or work threshold) while in scope; the buffers' hook.
struct EveryStepParallel {
  std::size_t roots;
  std::uint64_t work;
  bool shrink;
  explicit EveryStepParallel(bool shrinkBuffers)
      : roots(core::hierarchy::setParallelMinRootsForTest(0)),
        work(core::hierarchy::setParallelMinWorkForTest(0)),
        shrink(core::hierarchy::setShrinkPlanBuffersForTest(shrinkBuffers)) {}
  ~EveryStepParallel() {
    core::hierarchy::setParallelMinRootsForTest(roots);
    core::hierarchy::setParallelMinWorkForTest(work);
    core::hierarchy::setShrinkPlanBuffersForTest(shrink);
  }
  EveryStepParallel(const EveryStepParallel&) = delete;
  EveryStepParallel& operator=(const EveryStepParallel&) = delete;
};

std::vector<PathCase> cases14() {
  std::vector<PathCase> out = commonPathCases();
  core::ErosionParams p;
  p.dMax = 3;
  out.push_back({"kuhn8x4x4_d3",
                 oracle::makeJitteredKuhnMesh(8, 4, 4, 1.25, {-5, -2.5, -2.5}, 0.2, 9),
                 {-5, -2.5, -2.5},
                 {5, 2.5, 2.5},
                 p,
                 0.6,
                 1.6});
  return out;
}

TEST(Apply14, WorkersPlansAppliedEarlyGiveTheSerialBytes) {
  std::uint64_t workers0 = 0;
  core::hierarchy::earlyAppliedRootsForTest(&workers0);
  const std::uint64_t steps0 = core::hierarchy::parallelStepsForTest();
  const std::uint64_t stops0 = core::hierarchy::planBufferGrowStopsForTest();
  std::uint64_t shrinkStops = 0;
  std::size_t pathSteps = 0;
  for (const bool shrink : {false, true}) {
    const EveryStepParallel on(shrink);
    const std::uint64_t stopsBefore = core::hierarchy::planBufferGrowStopsForTest();
    for (const PathCase& c : cases14()) {
      for (const int threads : {2, 3}) {
        for (const std::uint32_t seed : {3u, 41u}) {
          core::ErosionParams pn = c.params;
          pn.threads = threads;
          core::HierarchicalMesh serial(c.mesh, c.params);
          core::HierarchicalMesh parallel(c.mesh, pn);
          const auto path = handPath(90, c.lo, c.hi, c.rMin, c.rMax, seed + 13 * threads);
          pathSteps += path.size();
          const std::string name = c.name + " threads " + std::to_string(threads) + " seed " +
                                   std::to_string(seed) + (shrink ? " shrunk" : "");
          for (std::size_t i = 0; i < path.size(); ++i) {
            const std::string where = name + " step " + std::to_string(i);
            expectSameStep14(parallel.erode(path[i]), serial.erode(path[i]), where);
            if (i % 15 == 14) expectSameState14(parallel, serial, where);
            if (HasFailure()) return;
          }
          expectSameState14(parallel, serial, name);
          if (HasFailure()) return;
        }
      }
    }
    if (shrink) shrinkStops = core::hierarchy::planBufferGrowStopsForTest() - stopsBefore;
  }
  std::uint64_t workers1 = 0;
  core::hierarchy::earlyAppliedRootsForTest(&workers1);
  const std::uint64_t parallelSteps = core::hierarchy::parallelStepsForTest() - steps0;
  // The paths are walked in parallel at most steps, the workers' plans are applied early, and
  // with empty buffers the workers' buffers grow during steps.
  EXPECT_GT(parallelSteps, pathSteps / 2);
  EXPECT_GT(workers1 - workers0, parallelSteps);
  EXPECT_GT(shrinkStops, 10u);
  EXPECT_GE(core::hierarchy::planBufferGrowStopsForTest() - stops0, shrinkStops);
}

}  // namespace
}  // namespace tetdrill

namespace tetdrill {
namespace {

// Every step of a hand path (seed) on each case parallel on 2 threads, against the serial walk:
// every StepResult and the whole saved state.
void expectTwoThreadsGiveTheSerialBytes(std::uint32_t seed) {
  const EveryStepParallel on(false);
  for (const PathCase& c : cases14()) {
    core::ErosionParams pn = c.params;
    pn.threads = 2;
    core::HierarchicalMesh serial(c.mesh, c.params);
    core::HierarchicalMesh parallel(c.mesh, pn);
    const auto path = handPath(90, c.lo, c.hi, c.rMin, c.rMax, seed);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const std::string where = c.name + " step " + std::to_string(i);
      expectSameStep14(parallel.erode(path[i]), serial.erode(path[i]), where);
      if (::testing::Test::HasFailure()) return;
    }
    expectSameState14(parallel, serial, c.name);
    if (::testing::Test::HasFailure()) return;
  }
}

// Session 16: on 2 threads each thread applies its own plans (worker 1, which plans from the
// front of the near list, while it plans; thread 0 after the join), on the nodes its walk has
// just read. The bytes are the serial walk's, the worker's plans are applied early, and nearly
// every root is applied by the thread that planned it (with thread 0 applying every plan, as in
// session 14, about half of them were not).
TEST(Apply16, OnTwoThreadsEachThreadAppliesItsOwnPlans) {
  std::uint64_t all0 = 0, workers0 = 0, taken0 = 0;
  const std::uint64_t own0 = core::hierarchy::ownAppliedRootsForTest(&all0, &taken0);
  core::hierarchy::earlyAppliedRootsForTest(&workers0);
  const std::uint64_t steps0 = core::hierarchy::parallelStepsForTest();
  expectTwoThreadsGiveTheSerialBytes(7);
  if (::testing::Test::HasFailure()) return;
  std::uint64_t all1 = 0, workers1 = 0, taken1 = 0;
  const std::uint64_t own = core::hierarchy::ownAppliedRootsForTest(&all1, &taken1) - own0;
  // The roots the worker took from the back of thread 0's range (session 17) are thread 0's to
  // apply after the join, by design; they are few (measured: 5-6 % of the roots), as the next
  // step's split gives the worker as many roots as it planned.
  const std::uint64_t taken = taken1 - taken0;
  EXPECT_LE(4 * taken, all1 - all0);
  const std::uint64_t all = all1 - all0 - taken;
  core::hierarchy::earlyAppliedRootsForTest(&workers1);
  const std::uint64_t parallelSteps = core::hierarchy::parallelStepsForTest() - steps0;
  EXPECT_GT(workers1 - workers0, parallelSteps);
  // Measured: 99 % (session 16: 97 %, of all roots; session 14's order: 79 %). A root is applied
  // by the other thread only when the applier stops early (the pool's capacity, a growing buffer,
  // a planner without its core), or when the worker took it from the back of thread 0's range.
  EXPECT_GE(static_cast<double>(own), 0.88 * static_cast<double>(all)) << own << " of " << all;
}

}  // namespace
}  // namespace tetdrill

namespace tetdrill {
namespace {

// Session 17: the applier's root waits only for its own face neighbours later in the near list
// (laterNeighbours), not for every root up to the last of them, and thread 0 plans the roots just
// after the split first (planAndApply). The bytes are the serial walk's, the neighbours found are
// a plain search's, and many roots are applied early while a root between them and their last
// neighbour is not planned yet: session 16's rule held each of those back, and the applier then
// applied most of its roots after it had planned its last.
TEST(Apply17, TheApplierWaitsOnlyForTheNeighboursOfItsRoot) {
  const bool previous = core::hierarchy::setEarlyBarCheckForTest(true);
  // Thread 0's plans ready first (as when it has its core and the applier is still planning): on a
  // loaded machine the two threads' order varies, and the count below with it.
  const bool previousOrder = core::hierarchy::setTailFirstForTest(true);
  std::uint64_t checked0 = 0, workers0 = 0;
  const std::uint64_t mismatches0 = core::hierarchy::earlyBarMismatchesForTest(&checked0);
  const std::uint64_t ahead0 = core::hierarchy::aheadAppliesForTest();
  const std::uint64_t early0 = core::hierarchy::earlyAppliedRootsForTest(&workers0);
  expectTwoThreadsGiveTheSerialBytes(5);
  std::uint64_t checked1 = 0;
  const std::uint64_t mismatches =
      core::hierarchy::earlyBarMismatchesForTest(&checked1) - mismatches0;
  const std::uint64_t ahead = core::hierarchy::aheadAppliesForTest() - ahead0;
  const std::uint64_t early = core::hierarchy::earlyAppliedRootsForTest() - early0;
  core::hierarchy::setEarlyBarCheckForTest(previous);
  core::hierarchy::setTailFirstForTest(previousOrder);
  EXPECT_GT(checked1 - checked0, 1000u);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(early, 0u);
  // Measured: 1,026 of 4,277 (24 %, the same every run with the hook). Session 16's rule: none.
  EXPECT_GE(static_cast<double>(ahead), 0.15 * static_cast<double>(early))
      << ahead << " of " << early;
}

}  // namespace
}  // namespace tetdrill
