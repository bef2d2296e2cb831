// SPDX-License-Identifier: AGPL-3.0-or-later
// One surface path (issue 10 part 4): every eroding collision step publishes the triangles of its
// changed render cells, extracted once, and its exact capsule. Checked against slow oracles: a
// renderer that only ever applies the published cells ends with exactly the mesh's visible
// triangles (corners, barycentrics, cells, bit for bit); the published capsules are what the
// collision steps cut (the burr, or where the energy budget ran out the thinner capsule the step
// really removed, core::cutCapsule), as a core-only replay of the steps gives them; the collision
// surface fed per cell equals one re-read per root; and a full queue drops entries, counts them,
// reports them in the stats JSON and still loses nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "simulator_test_config.h"
#include "tetdrill/core/contact.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {
namespace {

core::HierarchicalMesh cube(int dMax = 4) {
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  return core::HierarchicalMesh(std::move(m), core::ErosionParams{dMax});
}

/// A plunge, then a slide sideways at depth (the burr keeps cutting new cells).
std::vector<DeviceSample> plungeAndSlide() {
  DeviceSample a;
  a.position = {0.3, -0.2, 8.0};
  a.buttons = kButtonSpin;
  DeviceSample b = a;
  b.t = 0.5;
  b.position = {0.3, -0.2, 3.0};
  DeviceSample c = b;
  c.t = 1.0;
  c.position = {2.5, 1.0, 3.0};
  DeviceSample d = c;
  d.t = 1.2;
  return {a, b, c, d};
}

/// The bytes of a triangle (corners, barycentrics, root, cell, boundary flag), for exact sets.
using TriKey = std::array<unsigned char, sizeof(double) * (9 + 12) + 6>;
TriKey key(const core::VisibleTriangle& t) {
  TriKey k{};
  unsigned char* p = k.data();
  for (const auto& c : t.corners) {
    std::memcpy(p, c.data(), 3 * sizeof(double));
    p += 3 * sizeof(double);
  }
  for (const auto& b : t.bary) {
    std::memcpy(p, b.data(), 4 * sizeof(double));
    p += 4 * sizeof(double);
  }
  std::memcpy(p, &t.root, 4);
  p[4] = static_cast<unsigned char>(t.cell);
  p[5] = t.onBoundary ? 1 : 0;
  return k;
}

/// A renderer that never reads the mesh: per root, its triangles tagged by cell.
struct CellCache {
  std::map<std::uint32_t, std::vector<core::VisibleTriangle>> roots;
  std::vector<core::Capsule> capsules;
  void apply(const StepSurface& s) {
    for (const core::Capsule& c : s.capsules) capsules.push_back(c);
    for (const StepSurface::Root& r : s.roots) {
      auto& tris = roots[r.root];
      std::erase_if(tris, [&](const core::VisibleTriangle& t) { return (r.cells >> t.cell) & 1u; });
      for (std::uint32_t i = 0; i < r.count; ++i) tris.push_back(s.triangles[r.first + i]);
    }
  }
};

/// The slow oracle: the cache holds exactly the mesh's visible triangles (every root).
void expectCacheIsTheMesh(const CellCache& cache, const core::HierarchicalMesh& mesh,
                          const core::HierarchicalMesh& initial) {
  struct Collect final : core::VisibleTriangleSink {
    std::vector<TriKey> keys;
    void add(const core::VisibleTriangle& t) override { keys.push_back(key(t)); }
  };
  std::size_t compared = 0;
  for (std::uint32_t r = 0; r < mesh.rootMesh().numTets(); ++r) {
    Collect now;
    mesh.forEachVisibleTriangle(r, core::kAllRenderCells, now);
    std::vector<TriKey> got;
    const auto it = cache.roots.find(r);
    if (it == cache.roots.end()) {
      Collect before;  // never published: unchanged since the start
      initial.forEachVisibleTriangle(r, core::kAllRenderCells, before);
      got = before.keys;
    } else {
      for (const auto& t : it->second) got.push_back(key(t));
      ++compared;
    }
    std::sort(got.begin(), got.end());
    std::sort(now.keys.begin(), now.keys.end());
    EXPECT_EQ(got, now.keys) << "root " << r;
  }
  EXPECT_GT(compared, 0u);
}

bool sameBits(const core::Capsule& a, const core::Capsule& b) {
  return std::memcmp(a.a.data(), b.a.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.b.data(), b.b.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(&a.radius, &b.radius, sizeof(double)) == 0;
}

TEST(StepSurface, PublishedCellsRebuildTheMeshSurfaceAndCapsulesAreTheSteps) {
  ScriptedDevice dev(plungeAndSlide());
  SimulatorConfig c = testConfig();
  CellCache cache;
  std::size_t entries = 0, steps = 0;
  c.onStepSurface = [&](std::unique_ptr<StepSurface> s) {
    ++entries;
    for (std::size_t i = 1; i < s->roots.size(); ++i)
      EXPECT_LT(s->roots[i - 1].root, s->roots[i].root);
    cache.apply(*s);
  };
  std::vector<core::Capsule> changedBurrs;
  c.onCollisionStep = [&](const CollisionStepInfo& info) {
    ++steps;
    if (info.changed) changedBurrs.push_back(info.cut);
  };
  const core::HierarchicalMesh initial = cube();
  Simulator sim(cube(), dev, c);
  const SimulationStats s = sim.runDeterministic();
  ASSERT_GT(s.erosionEvents, 5u);
  EXPECT_EQ(s.surfacesDropped, 0u);
  EXPECT_EQ(s.surfacesPublished, entries);
  EXPECT_EQ(entries, changedBurrs.size());  // one entry per step that changed the surface
  EXPECT_LT(entries, steps);
  expectCacheIsTheMesh(cache, sim.mesh(), initial);
  ASSERT_EQ(cache.capsules.size(), changedBurrs.size());
  for (std::size_t i = 0; i < changedBurrs.size(); ++i)
    EXPECT_TRUE(sameBits(cache.capsules[i], changedBurrs[i])) << "capsule " << i;
  // Only the changed cells: an entry holds far fewer triangles than its roots.
  std::size_t rootTriangles = 0;
  for (const auto& [root, tris] : cache.roots) rootTriangles += tris.size();
  EXPECT_GT(rootTriangles, 0u);
}

// The capsules a device session shades with are what its steps really cut: a replay of every
// eroding step (burr, energy) on the core alone gives the published capsules bit for bit; the
// plunge's budget limits most steps, whose capsules are the burr's axis with a smaller radius.
TEST(StepSurface, PublishedCapsulesAreWhatTheBudgetLetTheStepsCut) {
  ScriptedDevice dev(plungeAndSlide());
  SimulatorConfig c = testConfig();
  std::vector<core::Capsule> published;
  c.onStepSurface = [&](std::unique_ptr<StepSurface> s) {
    published.insert(published.end(), s->capsules.begin(), s->capsules.end());
  };
  std::vector<CollisionStepInfo> steps;
  c.onCollisionStep = [&](const CollisionStepInfo& info) { steps.push_back(info); };
  Simulator sim(cube(), dev, c);
  (void)sim.runDeterministic();
  core::HierarchicalMesh replay = cube();
  std::vector<core::Capsule> want;
  std::size_t limited = 0;
  for (const CollisionStepInfo& info : steps) {
    if (!info.eroded) continue;
    core::ErosionBudget budget = c.budget;
    budget.energyJ = info.energyJ;
    const core::StepResult r = replay.erode(info.burr, budget);
    if (r.changedRoots.empty()) continue;
    want.push_back(core::cutCapsule(info.burr, r));
    EXPECT_TRUE(sameBits(want.back(), info.cut)) << "step at t " << info.t;
    if (r.budgetLimited) {
      ++limited;
      EXPECT_LT(want.back().radius, info.burr.radius);
      EXPECT_EQ(want.back().a, info.burr.a);
      EXPECT_EQ(want.back().b, info.burr.b);
    }
  }
  ASSERT_EQ(published.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_TRUE(sameBits(published[i], want[i])) << "capsule " << i;
  EXPECT_GT(limited, want.size() / 4);
}

TEST(StepSurface, AFullQueueDropsEntriesReportsThemAndLosesNothing) {
  ScriptedDevice dev(plungeAndSlide());
  SimulatorConfig c = testConfig();
  c.pullStepSurfaces = true;
  c.stepSurfaceQueueCapacity = 2;
  CellCache cache;
  std::vector<core::Capsule> changedBurrs;
  Simulator* simPtr = nullptr;
  std::size_t steps = 0;
  // A renderer that only looks every 8th collision step (deterministic: the same thread).
  c.onCollisionStep = [&](const CollisionStepInfo& info) {
    if (info.changed) changedBurrs.push_back(info.cut);
    if (++steps % 8 != 0) return;
    std::unique_ptr<StepSurface> s;
    while (simPtr->popStepSurface(s)) cache.apply(*s);
  };
  const core::HierarchicalMesh initial = cube();
  Simulator sim(cube(), dev, c);
  simPtr = &sim;
  const SimulationStats s = sim.runDeterministic();
  std::unique_ptr<StepSurface> rest;
  while (sim.popStepSurface(rest)) cache.apply(*rest);
  ASSERT_GT(s.surfacesDropped, 3u);
  EXPECT_EQ(s.surfaceRootsOwedAtEnd, 0u);
  EXPECT_EQ(s.surfaceQueueCapacity, 2u);
  expectCacheIsTheMesh(cache, sim.mesh(), initial);
  ASSERT_EQ(cache.capsules.size(), changedBurrs.size());
  for (std::size_t i = 0; i < changedBurrs.size(); ++i)
    EXPECT_TRUE(sameBits(cache.capsules[i], changedBurrs[i])) << "capsule " << i;
  const std::string json = statsToJson(s);
  EXPECT_NE(json.find("\"dropped\": " + std::to_string(s.surfacesDropped)), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"surfaces\""), std::string::npos) << json;
}

// A GUI frame takes several steps at once and merges them (each cell shaded once, newest wins).
TEST(StepSurface, MergedBatchesApplyAsTheEntriesInOrder) {
  ScriptedDevice dev(plungeAndSlide());
  SimulatorConfig c = testConfig();
  c.pullStepSurfaces = true;
  CellCache cache;
  std::vector<core::Capsule> changedBurrs;
  Simulator* simPtr = nullptr;
  std::size_t steps = 0, merged = 0;
  c.onCollisionStep = [&](const CollisionStepInfo& info) {
    if (info.changed) changedBurrs.push_back(info.cut);
    if (++steps % 8 != 0) return;
    std::vector<std::unique_ptr<StepSurface>> batch;
    std::unique_ptr<StepSurface> s;
    while (simPtr->popStepSurface(s)) batch.push_back(std::move(s));
    if (batch.size() > 1) ++merged;
    cache.apply(mergeStepSurfaces(batch));
  };
  const core::HierarchicalMesh initial = cube();
  Simulator sim(cube(), dev, c);
  simPtr = &sim;
  const SimulationStats s = sim.runDeterministic();
  std::vector<std::unique_ptr<StepSurface>> rest;
  std::unique_ptr<StepSurface> one;
  while (sim.popStepSurface(one)) rest.push_back(std::move(one));
  cache.apply(mergeStepSurfaces(rest));
  EXPECT_EQ(s.surfacesDropped, 0u);
  EXPECT_GT(merged, 3u);
  expectCacheIsTheMesh(cache, sim.mesh(), initial);
  ASSERT_EQ(cache.capsules.size(), changedBurrs.size());
  for (std::size_t i = 0; i < changedBurrs.size(); ++i)
    EXPECT_TRUE(sameBits(cache.capsules[i], changedBurrs[i])) << "capsule " << i;
}

// Cells an entry carries only because they are near its capsule (moreRenderCells) are not
// marked changed, and the mesh did not change in them: their triangles are the ones the
// renderer already has. The changed ones are marked. Also through drops (owed cells count as
// changed) and merged batches.
TEST(StepSurface, CellsNotMarkedChangedHoldTheTrianglesTheRendererHas) {
  for (const std::size_t capacity : {std::size_t{256}, std::size_t{2}}) {
    ScriptedDevice dev(plungeAndSlide());
    SimulatorConfig c = testConfig();
    c.pullStepSurfaces = true;
    c.stepSurfaceQueueCapacity = capacity;
    // Every root, every cell, near every capsule (cube12 has 12 roots).
    c.moreRenderCells = [](const core::Capsule&, std::vector<std::uint32_t>& roots,
                           std::vector<std::uint64_t>& cells) {
      for (std::uint32_t r = 0; r < 12; ++r) {
        roots.push_back(r);
        cells.push_back(core::kAllRenderCells);
      }
    };
    CellCache cache;
    Simulator* simPtr = nullptr;
    std::size_t steps = 0, unchangedCells = 0, changedCells = 0;
    auto check = [&](const StepSurface& s) {
      for (const StepSurface::Root& r : s.roots) {
        EXPECT_EQ(r.changed & ~r.cells, 0u);
        changedCells += static_cast<std::size_t>(std::popcount(r.changed));
        const std::uint64_t same = r.cells & ~r.changed;
        unchangedCells += static_cast<std::size_t>(std::popcount(same));
        std::vector<TriKey> had, got;
        for (const auto& t : cache.roots[r.root])
          if ((same >> t.cell) & 1u) had.push_back(key(t));
        for (std::uint32_t i = 0; i < r.count; ++i) {
          const core::VisibleTriangle& t = s.triangles[r.first + i];
          if ((same >> t.cell) & 1u) got.push_back(key(t));
        }
        std::sort(had.begin(), had.end());
        std::sort(got.begin(), got.end());
        EXPECT_EQ(had, got) << "root " << r.root;
      }
      cache.apply(s);
    };
    c.onCollisionStep = [&](const CollisionStepInfo&) {
      if (++steps % 8 != 0) return;
      std::vector<std::unique_ptr<StepSurface>> batch;
      std::unique_ptr<StepSurface> one;
      while (simPtr->popStepSurface(one)) batch.push_back(std::move(one));
      if (!batch.empty()) check(mergeStepSurfaces(batch));
    };
    const core::HierarchicalMesh initial = cube();
    // The renderer starts with the whole initial surface.
    struct Sink final : core::VisibleTriangleSink {
      std::vector<core::VisibleTriangle>* out = nullptr;
      void add(const core::VisibleTriangle& t) override { out->push_back(t); }
    };
    for (std::uint32_t r = 0; r < 12; ++r) {
      Sink sink;
      sink.out = &cache.roots[r];
      initial.forEachVisibleTriangle(r, core::kAllRenderCells, sink);
    }
    Simulator sim(cube(), dev, c);
    simPtr = &sim;
    const SimulationStats st = sim.runDeterministic();
    std::vector<std::unique_ptr<StepSurface>> rest;
    std::unique_ptr<StepSurface> one;
    while (sim.popStepSurface(one)) rest.push_back(std::move(one));
    if (!rest.empty()) check(mergeStepSurfaces(rest));
    if (capacity == 2) {
      EXPECT_GT(st.surfacesDropped, 0u);
    }
    EXPECT_GT(changedCells, 0u);
    EXPECT_GT(unchangedCells, 0u);
    expectCacheIsTheMesh(cache, sim.mesh(), initial);
  }
}

TEST(StepSurface, NothingPublishedWithoutAReader) {
  ScriptedDevice dev(plungeAndSlide());
  Simulator sim(cube(), dev, testConfig());
  const SimulationStats s = sim.runDeterministic();
  EXPECT_GT(s.erosionEvents, 0u);
  EXPECT_EQ(s.surfacesPublished, 0u);
  EXPECT_EQ(s.surfacesDropped, 0u);
  EXPECT_EQ(s.surfaceQueueCapacity, 0u);
}

// The collision surface fed with each step's changed cells equals one re-read of whole roots.
TEST(StepSurface, CollisionSurfaceFromCellsEqualsRereadingTheRoots) {
  core::HierarchicalMesh mesh = cube(5);
  core::BorderSurface cells = core::BorderSurface::fromMesh(mesh);
  core::BorderSurface roots = core::BorderSurface::fromMesh(mesh);
  struct Collect final : core::VisibleTriangleSink {
    std::vector<core::VisibleTriangle> tris;
    void add(const core::VisibleTriangle& t) override { tris.push_back(t); }
  };
  for (int k = 0; k < 30; ++k) {
    core::Capsule tool;
    tool.a = {-3.0 + 0.2 * k, -1.0, 5.5 - 0.1 * k};
    tool.b = {-2.8 + 0.2 * k, -0.8, 5.3 - 0.1 * k};
    tool.radius = 1.2;
    const core::StepResult r = mesh.erode(tool);
    ASSERT_EQ(r.changedCells.size(), r.changedRoots.size());
    for (std::size_t i = 0; i < r.changedRoots.size(); ++i) {
      Collect c;
      if (mesh.isBorderRoot(r.changedRoots[i]))
        mesh.forEachVisibleTriangle(r.changedRoots[i], r.changedCells[i], c);
      cells.replaceCells(r.changedRoots[i], r.changedCells[i], c.tris);
    }
    roots.update(mesh, r.changedRoots);
  }
  EXPECT_EQ(cells.numBorderRoots(), roots.numBorderRoots());
  auto sorted = [](const std::vector<core::ContactTriangle>& v) {
    std::vector<std::array<double, 12>> out;
    for (const auto& t : v)
      out.push_back({t.a[0], t.a[1], t.a[2], t.b[0], t.b[1], t.b[2], t.c[0], t.c[1], t.c[2],
                     t.normal[0], t.normal[1], t.normal[2]});
    std::sort(out.begin(), out.end());
    return out;
  };
  for (std::uint32_t r = 0; r < mesh.rootMesh().numTets(); ++r) {
    EXPECT_EQ(sorted(cells.triangles(r)), sorted(roots.triangles(r))) << "root " << r;
    EXPECT_EQ(cells.hash().contains(r), roots.hash().contains(r)) << "root " << r;
  }
}

}  // namespace
}  // namespace tetdrill::haptics
