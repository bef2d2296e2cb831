// SPDX-License-Identifier: AGPL-3.0-or-later
// Erosion on several threads (issue 10, "Both cores"): the roots near the tool are planned in
// parallel and applied serially in root order, so a path eroded with 2 or 3 threads gives byte
// for byte the state of the serial walk (1 thread): every StepResult, the saved session, the
// remaining sub-tets (what the VTU holds) and the visible surface. Random hand-like paths
// (reversals, zig-zags, stops, radius changes, jumps), the bench's slow regime at the limit, a
// protected case, budget steps and fragment removal in between, copies and thread-count changes.
// 2 threads walk every step with several near roots in parallel (the thresholds off), 3 threads
// use the default near-roots threshold (core/src/erosion.h, walkParallel) and no work threshold
// (the test meshes' steps have little work: with it, they would walk nearly all serially);
// workers that never join (a loaded machine) and thresholds (near roots, the last step's work)
// that switch on and off within a path give the same bytes.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "erosion.h"
#include "erosion_threads.h"
#include "hand_path.h"
#include "oracle_scenarios.h"
#include "tetdrill/core/distance_field.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/protection.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill {
namespace {

// bytes: also the same memory (not after a copy, whose vectors have no spare capacity).
void expectSameState(const core::HierarchicalMesh& a, const core::HierarchicalMesh& b,
                     const std::string& where, bool bytes = true) {
  ASSERT_TRUE(saved(a) == saved(b)) << where << ": saved sessions differ";
  const core::SubTetMesh ra = a.remainingSubTets(), rb = b.remainingSubTets();
  EXPECT_EQ(ra.points, rb.points) << where;
  EXPECT_EQ(ra.tets, rb.tets) << where;
  EXPECT_EQ(ra.nodeIndex, rb.nodeIndex) << where;
  const core::SurfaceMesh sa = a.visibleSurface(), sb = b.visibleSurface();
  EXPECT_EQ(sa.points, sb.points) << where;
  EXPECT_EQ(sa.triangles, sb.triangles) << where;
  const core::HierarchyStats ta = a.stats(), tb = b.stats();
  EXPECT_EQ(ta.nodes, tb.nodes) << where;
  if (bytes) {
    EXPECT_EQ(ta.bytes, tb.bytes) << where;
  }
  EXPECT_EQ(a.remainingVolumeMm3(), b.remainingVolumeMm3()) << where;
}

void expectSameStep(const core::StepResult& a, const core::StepResult& b,
                    const std::string& where) {
  EXPECT_EQ(a.changedRoots, b.changedRoots) << where;
  EXPECT_EQ(a.changedCells, b.changedCells) << where;
  EXPECT_EQ(a.removedVolumeMm3, b.removedVolumeMm3) << where;
  EXPECT_EQ(a.erasedNodes, b.erasedNodes) << where;
  EXPECT_EQ(a.refinedNodes, b.refinedNodes) << where;
  EXPECT_EQ(a.visitedNodes, b.visitedNodes) << where;
  EXPECT_EQ(a.protectedLeaves, b.protectedLeaves) << where;
}

// The parallel pass's thresholds (walkParallel: near roots, the last step's work) while
// in scope; MinRoots(0) walks every step with several near roots in parallel.
struct MinRoots {
  std::size_t previous;
  std::uint64_t previousWork;
  explicit MinRoots(std::size_t roots, std::uint64_t work = 0)
      : previous(core::hierarchy::setParallelMinRootsForTest(roots)),
        previousWork(core::hierarchy::setParallelMinWorkForTest(work)) {}
  ~MinRoots() {
    core::hierarchy::setParallelMinRootsForTest(previous);
    core::hierarchy::setParallelMinWorkForTest(previousWork);
  }
  MinRoots(const MinRoots&) = delete;
  MinRoots& operator=(const MinRoots&) = delete;
};

// Erodes `path` with 1, 2 and 3 threads, comparing every step, and the whole state every
// `every` steps. Returns the largest number of roots one step changed (the parallel pass runs
// only when several roots are near the tool: the test must reach it).
std::size_t runThreads(const core::TetMesh& mesh, const core::ErosionParams& params,
                       const std::vector<core::Capsule>& path, int every, const std::string& name,
                       const std::shared_ptr<const core::Protection>& protection = nullptr) {
  std::vector<core::HierarchicalMesh> hm;
  for (int t = 1; t <= 3; ++t) {
    core::ErosionParams p = params;
    p.threads = t;
    hm.emplace_back(mesh, p);
    hm.back().setProtection(protection);
  }
  std::size_t most = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const std::string where = name + " step " + std::to_string(i);
    const core::StepResult ref = hm[0].erode(path[i]);
    most = std::max(most, ref.changedRoots.size());
    for (std::size_t t = 1; t < hm.size(); ++t) {
      const MinRoots threshold(t == 1 ? 0 : core::hierarchy::kParallelMinRoots, 0);
      expectSameStep(hm[t].erode(path[i]), ref, where + " threads " + std::to_string(t + 1));
    }
    if ((i + 1) % static_cast<std::size_t>(every) == 0 || i + 1 == path.size()) {
      for (std::size_t t = 1; t < hm.size(); ++t) {
        expectSameState(hm[t], hm[0], where + " threads " + std::to_string(t + 1));
      }
    }
    if (::testing::Test::HasFailure()) return most;
  }
  return most;
}

using Case = PathCase;

std::vector<Case> cases() {
  std::vector<Case> out = commonPathCases();
  core::ErosionParams p;
  p.aMin = 0.0;
  p.dMax = 3;
  p.incremental = false;
  out.push_back({"kuhn5_d3_full_walk",
                 oracle::makeJitteredKuhnMesh(5, 5, 5, 2.0, {-5, -5, -5}, 0.2, 3),
                 {-5, -5, -5},
                 {5, 5, 5},
                 p,
                 0.4,
                 1.6});
  return out;
}

// The default of the GUI and the CLI (auto): a second erosion thread only where the haptic,
// render and GUI threads still have a core each.
TEST(ParallelErosion, AutoThreadsTakeASecondCoreFromFourHardwareThreads) {
  EXPECT_EQ(core::autoErosionThreads(0u), 1);  // unknown
  EXPECT_EQ(core::autoErosionThreads(1u), 1);
  EXPECT_EQ(core::autoErosionThreads(2u), 1);
  EXPECT_EQ(core::autoErosionThreads(3u), 1);
  EXPECT_EQ(core::autoErosionThreads(4u), 2);
  EXPECT_EQ(core::autoErosionThreads(128u), 2);
  const int here = core::autoErosionThreads();
  EXPECT_TRUE(here == 1 || here == 2) << here;
}

TEST(ParallelErosion, HandPathsAreByteIdenticalFor1To3Threads) {
  for (const Case& c : cases()) {
    for (std::uint32_t seed : {21u, 22u}) {
      const auto path = handPath(150, c.lo, c.hi, c.rMin, c.rMax, seed + 7 * c.params.dMax);
      const std::size_t most =
          runThreads(c.mesh, c.params, path, 25, c.name + " seed " + std::to_string(seed));
      if (HasFailure()) return;
      EXPECT_GE(most, 2u) << c.name << ": the parallel pass needs several roots per step";
    }
  }
}

TEST(ParallelErosion, OracleScenariosAreByteIdentical) {
  for (const oracle::Scenario& s : oracle::oracleScenarios()) {
    std::vector<core::Capsule> path;
    for (const core::Capsule& k : s.path) {
      path.push_back(k);
      const auto tail = handPath(8, s.lo, s.hi, 0.5, 2.0, static_cast<std::uint32_t>(path.size()));
      path.insert(path.end(), tail.begin(), tail.end());
    }
    runThreads(s.mesh, s.params, path, 10, s.name);
    if (HasFailure()) return;
  }
}

// The bench's regime: 10 um steps at the limit over a many-root mesh, reversing, zig-zagging
// over the own groove, stopping, changing radius and jumping.
TEST(ParallelErosion, SlowStrokesAtTheLimitAreByteIdentical) {
  core::ErosionParams p;
  p.dMax = 3;
  const core::TetMesh mesh = oracle::makeJitteredKuhnMesh(8, 4, 4, 1.25, {-5, -2.5, -2.5}, 0.2, 9);
  std::vector<core::Capsule> path;
  Vec3 pos{-4.0, -0.5, 2.2};
  double r = 0.9;
  auto move = [&path, &pos, &r](const Vec3& d, int n) {
    for (int k = 0; k < n; ++k) {
      const Vec3 next = oracle::add(pos, d);
      path.push_back({pos, next, r});
      pos = next;
    }
  };
  move({0.02, 0.0, -0.002}, 120);
  move({-0.02, 0.0, 0.0}, 40);
  for (int z = 0; z < 4; ++z) move({0.01, z % 2 ? 0.03 : -0.03, 0.0}, 15);
  for (int k = 0; k < 4; ++k) path.push_back({pos, pos, r});
  r = 1.2;
  move({0.0, 0.02, -0.004}, 30);
  pos = {2.5, 0.5, 2.4};
  path.push_back({pos, pos, r});
  move({0.02, -0.01, -0.002}, 60);
  const std::size_t most = runThreads(mesh, p, path, 30, "kuhn_slow");
  EXPECT_GE(most, 4u);
}

// With a Protection, the kept leaves (protectedLeaves) are planned too.
TEST(ParallelErosion, ProtectedDrillingIsByteIdentical) {
  core::FieldGrid g;
  const double h = 0.25;
  const Vec3 lo{-6, -6, -7};
  for (int a = 0; a < 3; ++a) g.size[a] = static_cast<std::size_t>(std::ceil(12.0 / h)) + 1;
  g.spacing = {h, h, h};
  g.origin = lo;
  std::vector<float> v(g.size[0] * g.size[1] * g.size[2]);
  for (std::size_t k = 0; k < g.size[2]; ++k)
    for (std::size_t j = 0; j < g.size[1]; ++j)
      for (std::size_t i = 0; i < g.size[0]; ++i)
        v[i + g.size[0] * (j + g.size[1] * k)] = static_cast<float>(lo[2] + h * k + 2.0);
  core::Structure plane;
  plane.name = "plane";
  plane.marginMm = 1.0;
  plane.field = std::make_shared<const core::DistanceField>(g, std::move(v));
  const auto protection = std::make_shared<const core::Protection>(std::vector{plane});
  core::ErosionParams p;
  p.dMax = 3;
  const core::TetMesh mesh = oracle::makeJitteredKuhnMesh(5, 5, 5, 2.0, {-5, -5, -5}, 0.2, 12);
  const auto path = handPath(120, {-4, -4, -3}, {4, 4, 4}, 0.8, 1.6, 5);
  runThreads(mesh, p, path, 20, "protected", protection);
}

// Budget steps and fragment removal (serial) between parallel steps, a copy that erodes on with
// its own pool, a thread-count change and a loaded session.
TEST(ParallelErosion, BudgetFragmentsCopiesAndThreadChanges) {
  const Case c = cases()[1];
  core::ErosionParams p1 = c.params;
  core::ErosionParams p2 = c.params;
  p2.threads = 2;
  core::HierarchicalMesh serial(c.mesh, p1);
  core::HierarchicalMesh parallel(c.mesh, p2);
  const auto path = handPath(160, c.lo, c.hi, c.rMin, c.rMax, 77);
  for (int part = 0; part < 4; ++part) {
    for (int k = 0; k < 40; ++k) {
      const core::Capsule& cap = path[static_cast<std::size_t>(40 * part + k)];
      expectSameStep(parallel.erode(cap), serial.erode(cap), "part " + std::to_string(part));
    }
    core::ErosionBudget ba, bb;
    ba.energyJ = bb.energyJ = 0.02;
    expectSameStep(parallel.erode(path[40 * part], ba), serial.erode(path[40 * part], bb),
                   "budget");
    core::StepResult fa, fb;
    (void)parallel.fragments(0.5, &fa);
    (void)serial.fragments(0.5, &fb);
    EXPECT_EQ(fa.changedRoots, fb.changedRoots);
    expectSameState(parallel, serial, "after budget and fragments " + std::to_string(part),
                    part <= 1);
    if (HasFailure()) return;
    if (part == 1) {
      core::HierarchicalMesh copy = parallel;  // its own pool, made on its first step
      copy.setThreads(3);
      parallel = copy;
    }
  }
  std::istringstream is(saved(parallel));
  core::HierarchicalMesh loaded = core::HierarchicalMesh::load(is);
  EXPECT_EQ(loaded.params().threads, 1);
  loaded.setThreads(2);
  for (const auto& cap : handPath(40, c.lo, c.hi, c.rMin, c.rMax, 99)) {
    expectSameStep(loaded.erode(cap), serial.erode(cap), "loaded");
  }
  expectSameState(loaded, serial, "loaded", false);
}

// The slow strokes at the limit over a many-root mesh (see above).
std::vector<core::Capsule> slowStrokes(double dx) {
  std::vector<core::Capsule> path;
  Vec3 pos{-4.0, -0.5, 2.2};
  for (int k = 0; k < 150; ++k) {
    const Vec3 next = oracle::add(pos, {dx, 0.002, -0.003});
    path.push_back({pos, next, 1.0});
    pos = next;
  }
  for (int k = 0; k < 60; ++k) {
    const Vec3 next = oracle::add(pos, {-dx, 0.0, 0.0});
    path.push_back({pos, next, 1.0});
    pos = next;
  }
  return path;
}

// A threshold between the smallest and the largest near list of a path: some steps are walked
// in parallel, some serially, on the same hierarchy, and every step and the final state are
// those of the serial walk. The thresholds are tried from small to large until one splits the
// path (the near lists depend on the root grid's cells).
TEST(ParallelErosion, SerialThresholdSwitchesOnAndOff) {
  core::ErosionParams p1;
  p1.dMax = 3;
  core::ErosionParams p2 = p1;
  p2.threads = 2;
  const core::TetMesh mesh = oracle::makeJitteredKuhnMesh(8, 4, 4, 1.25, {-5, -2.5, -2.5}, 0.2, 9);
  const auto path = slowStrokes(0.02);
  bool split = false;
  for (std::size_t roots = 16; roots <= 768 && !split; roots += roots / 4) {
    core::HierarchicalMesh serial(mesh, p1);
    core::HierarchicalMesh parallel(mesh, p2);
    const MinRoots threshold(roots);
    std::size_t parallelSteps = 0, serialSteps = 0;
    for (std::size_t i = 0; i < path.size(); ++i) {
      const std::uint64_t before = core::hierarchy::parallelStepsForTest();
      const core::StepResult b = parallel.erode(path[i]);
      const std::uint64_t ran = core::hierarchy::parallelStepsForTest() - before;
      ASSERT_LE(ran, 1u);
      ++(ran ? parallelSteps : serialSteps);
      expectSameStep(b, serial.erode(path[i]), "step " + std::to_string(i));
    }
    expectSameState(parallel, serial, "threshold " + std::to_string(roots));
    if (HasFailure()) return;
    split = parallelSteps >= 20 && serialSteps >= 20;
  }
  EXPECT_TRUE(split) << "no threshold walks some steps in parallel and some serially";
}

// walkParallel's choice by work along a path, as the rule says: step i is walked in parallel iff
// the step before had at least minWork of work (3/4 of minWork if that step was parallel).
std::vector<bool> parallelByWork(const std::vector<std::uint64_t>& works, std::uint64_t minWork,
                                 bool hysteresis) {
  std::vector<bool> out;
  bool on = false;
  std::uint64_t last = 0;
  for (const std::uint64_t w : works) {
    on = last >= (on && hysteresis ? minWork - minWork / 4 : minWork);
    out.push_back(on);
    last = w;
  }
  return out;
}

std::size_t switches(const std::vector<bool>& on) {
  std::size_t n = 0;
  for (std::size_t i = 1; i < on.size(); ++i) n += on[i] != on[i - 1];
  return n;
}

// The work threshold (walkParallel): along a path whose work per step rises and falls (fresh
// material, then back over its own groove, faster), the steps go parallel and serial as the rule
// says from the work counts of a run walked all serially (counts, not clocks: the same on every
// run, whatever was walked in parallel), the hysteresis shows, and every step and the final state
// (saved session, the VTU's sub-tets) are the 1-thread walk's. Negative controls: the rule
// without hysteresis disagrees with what ran, and one step more on one side makes the compared
// bytes differ.
TEST(ParallelErosion, WorkThresholdSwitchesOnAndOffWithHysteresis) {
  core::ErosionParams p1;
  p1.dMax = 3;
  core::ErosionParams p2 = p1;
  p2.threads = 2;
  const core::TetMesh mesh = oracle::makeJitteredKuhnMesh(8, 4, 4, 1.25, {-5, -2.5, -2.5}, 0.2, 9);
  std::vector<core::Capsule> path = slowStrokes(0.02);
  for (const core::Capsule& c : slowStrokes(0.05)) path.push_back(c);
  // Each step's work, every step walked serially by walkParallel.
  const auto erodeWorks = [&path, &mesh, &p2](std::uint64_t minWork, std::vector<bool>* ran,
                                              core::HierarchicalMesh* serial) {
    core::HierarchicalMesh hm(mesh, p2);
    const MinRoots threshold(0, minWork);
    std::vector<std::uint64_t> works;
    for (std::size_t i = 0; i < path.size(); ++i) {
      std::uint64_t walked0 = 0, walked1 = 0;
      (void)core::hierarchy::lastStepWorkForTest(&walked0);
      const std::uint64_t before = core::hierarchy::parallelStepsForTest();
      const core::StepResult b = hm.erode(path[i]);
      works.push_back(core::hierarchy::lastStepWorkForTest(&walked1));
      EXPECT_EQ(walked1 - walked0, 1u) << "step " << i << ": not walked by walkParallel";
      if (ran) ran->push_back(core::hierarchy::parallelStepsForTest() - before == 1);
      if (serial) expectSameStep(b, serial->erode(path[i]), "step " + std::to_string(i));
      if (serial && (i + 1) % 40 == 0) expectSameState(hm, *serial, "step " + std::to_string(i));
      if (::testing::Test::HasFailure()) return works;
    }
    if (serial) {
      expectSameState(hm, *serial, "work threshold " + std::to_string(minWork));
      (void)hm.erode({{0.0, 0.0, 0.0}, {1.0, 0.5, 0.0}, 1.0});
      EXPECT_NE(saved(hm), saved(*serial)) << "negative control: one more step";
    }
    return works;
  };
  std::vector<bool> none;
  const std::vector<std::uint64_t> works = erodeWorks(~std::uint64_t{0}, &none, nullptr);
  if (HasFailure()) return;
  EXPECT_EQ(std::count(none.begin(), none.end(), true), 0);
  // A threshold that splits the path, with switches both ways and a visible hysteresis.
  std::vector<std::uint64_t> sorted = works;
  std::sort(sorted.begin(), sorted.end());
  std::uint64_t minWork = 0;
  for (std::size_t q = sorted.size() / 4; q < 3 * sorted.size() / 4 && minWork == 0; ++q) {
    const std::vector<bool> on = parallelByWork(works, sorted[q], true);
    const auto n = static_cast<std::size_t>(std::count(on.begin(), on.end(), true));
    if (sorted[q] > 0 && n >= 20 && on.size() - n >= 20 && switches(on) >= 4 &&
        on != parallelByWork(works, sorted[q], false)) {
      minWork = sorted[q];
    }
  }
  ASSERT_GT(minWork, 0u) << "no threshold splits the path with a visible hysteresis";
  core::HierarchicalMesh serial(mesh, p1);
  std::vector<bool> ran;
  EXPECT_EQ(erodeWorks(minWork, &ran, &serial), works);
  EXPECT_EQ(ran, parallelByWork(works, minWork, true)) << "minWork " << minWork;
  EXPECT_NE(ran, parallelByWork(works, minWork, false));
}

// The applier applies the plans in root order while the others still plan (laterNeighbours,
// fitsCapacity); limited to 0, 1 or 3 roots a step (as when the
// pool's capacity would run out mid-step) or not at all, the bytes are the serial walk's, and
// without a limit some roots are applied early.
TEST(ParallelErosion, EarlyApplyStoppedMidStepGivesTheSameBytes) {
  core::ErosionParams p1;
  p1.dMax = 3;
  const core::TetMesh mesh = oracle::makeJitteredKuhnMesh(8, 4, 4, 1.25, {-5, -2.5, -2.5}, 0.2, 9);
  const auto path = slowStrokes(0.02);
  for (const std::size_t limit :
       {std::size_t{0}, std::size_t{1}, std::size_t{3}, ~std::size_t{0}}) {
    for (const int threads : {2, 3}) {
      core::ErosionParams p2 = p1;
      p2.threads = threads;
      core::HierarchicalMesh serial(mesh, p1);
      core::HierarchicalMesh parallel(mesh, p2);
      const MinRoots threshold(0);
      const std::size_t previous = core::hierarchy::setEarlyApplyLimitForTest(limit);
      const std::uint64_t before = core::hierarchy::earlyAppliedRootsForTest();
      for (std::size_t i = 0; i < path.size(); ++i) {
        expectSameStep(parallel.erode(path[i]), serial.erode(path[i]),
                       "limit " + std::to_string(limit) + " step " + std::to_string(i));
      }
      const std::uint64_t early = core::hierarchy::earlyAppliedRootsForTest() - before;
      core::hierarchy::setEarlyApplyLimitForTest(previous);
      expectSameState(parallel, serial, "limit " + std::to_string(limit));
      if (HasFailure()) return;
      if (limit == 0) {
        EXPECT_EQ(early, 0u);
      } else if (limit == 1) {
        EXPECT_LE(early, path.size());
      } else if (limit == ~std::size_t{0}) {
        EXPECT_GT(early, path.size()) << "threads " << threads;
      }
    }
  }
}

// What the early apply waits for (laterNeighbours: computed once per root, the positions of its
// face neighbours after it in the near list) holds a root back at exactly the positions where a
// plain search of the near list finds one of its neighbours at or beyond the position, on every
// root of every parallel step of a hand path.
TEST(ParallelErosion, EarlyApplyBarMatchesAPlainSearch) {
  const Case c = cases()[1];
  core::ErosionParams p2 = c.params;
  p2.threads = 2;
  core::HierarchicalMesh parallel(c.mesh, p2);
  const MinRoots threshold(0);
  const bool previous = core::hierarchy::setEarlyBarCheckForTest(true);
  std::uint64_t checked0 = 0, checked1 = 0;
  const std::uint64_t mismatches0 = core::hierarchy::earlyBarMismatchesForTest(&checked0);
  for (const core::Capsule& capsule : handPath(60, c.lo, c.hi, c.rMin, c.rMax, 17)) {
    parallel.erode(capsule);
  }
  const std::uint64_t mismatches1 = core::hierarchy::earlyBarMismatchesForTest(&checked1);
  core::hierarchy::setEarlyBarCheckForTest(previous);
  EXPECT_GT(checked1 - checked0, 500u);
  EXPECT_EQ(mismatches1 - mismatches0, 0u);
}

// Workers that never join (as on a machine too loaded for them to wake in time): the caller
// plans every root alone, and the bytes are the same.
TEST(ParallelErosion, WorkersThatNeverJoinGiveTheSameBytes) {
  const Case c = cases()[1];
  core::ErosionParams p1 = c.params;
  core::ErosionParams p2 = c.params;
  p2.threads = 2;
  core::HierarchicalMesh serial(c.mesh, p1);
  core::HierarchicalMesh parallel(c.mesh, p2);
  const MinRoots threshold(0);
  core::hierarchy::ErosionThreads::setWorkersIdleForTest(true);
  const std::uint64_t before = core::hierarchy::parallelStepsForTest();
  const auto path = handPath(80, c.lo, c.hi, c.rMin, c.rMax, 31);
  for (std::size_t i = 0; i < path.size(); ++i) {
    expectSameStep(parallel.erode(path[i]), serial.erode(path[i]), "step " + std::to_string(i));
  }
  core::hierarchy::ErosionThreads::setWorkersIdleForTest(false);
  EXPECT_GT(core::hierarchy::parallelStepsForTest() - before, 20u);
  expectSameState(parallel, serial, "idle workers");
}

TEST(ParallelErosion, ThreadCountOutOfRangeIsAnInputError) {
  core::ErosionParams p;
  p.threads = 0;
  EXPECT_THROW(core::HierarchicalMesh(core::makeCube12(10.0), p), InputError);
  core::HierarchicalMesh hm(core::makeCube12(10.0));
  EXPECT_THROW(hm.setThreads(65), InputError);
  EXPECT_NO_THROW(hm.setThreads(64));
}

}  // namespace
}  // namespace tetdrill
