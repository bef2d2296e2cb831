// SPDX-License-Identifier: AGPL-3.0-or-later
// The simulator: deterministic runs with a virtual clock (erosion where the script drilled, the
// pressure threshold, device loss, stale contact), and short real-thread runs (forces finite and
// within the limit, erosion on the drilled path, no allocation in the haptic loop).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <thread>

#include "alloc_counter.h"
#include "simulator_test_config.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {
namespace {

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

core::HierarchicalMesh cube(int dMax = 4) {
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  return core::HierarchicalMesh(std::move(m), core::ErosionParams{dMax});
}

// The burr comes down the z axis from 8 mm to `bottomZ` (the cube's top face is at z = 5) in
// `downS` seconds and stays there until `endS`.
std::vector<DeviceSample> drillDown(double bottomZ, double downS, double endS,
                                    std::uint32_t buttons = kButtonSpin) {
  std::vector<DeviceSample> rows;
  DeviceSample a;
  a.t = 0.0;
  a.position = {0.3, -0.2, 8.0};
  a.buttons = buttons;
  DeviceSample b = a;
  b.t = downS;
  b.position[2] = bottomZ;
  DeviceSample c = b;
  c.t = endS;
  rows = {a, b, c};
  return rows;
}

void expectSitesOnTheDrillPath(const std::vector<Vec3>& sites, double bottomZ) {
  for (const Vec3& p : sites) {
    EXPECT_NEAR(p[0], 0.3, 1e-6);
    EXPECT_NEAR(p[1], -0.2, 1e-6);
    EXPECT_LE(p[2], 5.0 + 1.5 + 1e-9);  // the burr touched the top face
    EXPECT_GE(p[2], bottomZ - 1e-9);
  }
}

TEST(SimulatorDeterministic, ErodesWhereTheScriptDrills) {
  ScriptedDevice dev(drillDown(2.0, 1.0, 1.5));
  Simulator sim(cube(), dev, testConfig());
  const double before = sim.mesh().remainingVolumeMm3();
  const SimulationStats s = sim.runDeterministic();
  EXPECT_EQ(s.ticks, 1500u);
  EXPECT_TRUE(s.allForcesFinite);
  EXPECT_LE(s.maxForceN, 3.0 * (1 + 1e-12));
  EXPECT_GT(s.maxForceN, 0.3);
  EXPECT_GT(s.erosionEvents, 5u);
  EXPECT_GT(s.removedVolumeMm3, 1.0);
  EXPECT_NEAR(before - sim.mesh().remainingVolumeMm3(), s.removedVolumeMm3, 1e-6);
  EXPECT_GT(s.changedRootsReceived, 0u);
  expectSitesOnTheDrillPath(sim.erosionSites(), 2.0);
  // Every force within the limit at every tick.
  for (const auto& f : sim.forceLog()) ASSERT_LE(norm(f.force), 3.0 * (1 + 1e-12));
}

TEST(SimulatorDeterministic, NoErosionWithoutSpinOrBelowThePressureThreshold) {
  {
    ScriptedDevice dev(drillDown(3.0, 0.5, 0.8, /*buttons=*/0));
    Simulator sim(cube(), dev, testConfig());
    const SimulationStats s = sim.runDeterministic();
    EXPECT_EQ(s.erosionEvents, 0u);
    EXPECT_EQ(s.removedVolumeMm3, 0.0);
    EXPECT_GT(s.maxForceN, 1.0);  // it pushes back all the same
  }
  {
    // Burr bottom 0.2 mm below the surface: pressure 0.8 N/mm * 0.2 mm = 0.16 N < 0.3 N.
    ScriptedDevice dev(drillDown(5.0 + 1.5 - 0.2, 0.5, 0.8));
    Simulator sim(cube(), dev, testConfig());
    const SimulationStats s = sim.runDeterministic();
    EXPECT_EQ(s.erosionEvents, 0u);
    EXPECT_GT(s.maxForceN, 0.1);
    EXPECT_LT(s.maxForceN, 0.3);
  }
  {
    // The same touch with a lower threshold erodes.
    ScriptedDevice dev(drillDown(5.0 + 1.5 - 0.2, 0.5, 0.8));
    SimulatorConfig c = testConfig();
    c.erosion.pressureThresholdN = 0.1;
    Simulator sim(cube(), dev, c);
    EXPECT_GT(sim.runDeterministic().erosionEvents, 0u);
  }
}

TEST(SimulatorDeterministic, DensityMakesErosionSlower) {
  auto removed = [](float hu) {
    core::TetMesh m = core::makeCube12(10.0);
    core::validateAndOrient(m, "cube12");
    m.density.assign(m.numTets(), hu);
    ScriptedDevice dev(drillDown(3.0, 0.3, 0.6));
    Simulator sim(core::HierarchicalMesh(std::move(m), core::ErosionParams{4}), dev, testConfig());
    return sim.runDeterministic().removedVolumeMm3;
  };
  const double soft = removed(400.0f), hard = removed(1800.0f);
  EXPECT_GT(soft, 0.0);
  EXPECT_GT(soft, hard * 1.2);
}

// Wraps a device and makes it disappear between two times.
class FlakyDevice final : public Device {
 public:
  FlakyDevice(Device& inner, double from, double to) : inner_(inner), from_(from), to_(to) {}
  std::string name() const override { return "flaky"; }
  double forceLimitN() const override { return inner_.forceLimitN(); }
  bool poll(double t, DeviceSample& out) override {
    const bool gone = t >= from_ && t < to_;
    if (gone && !wasGone_) lost_.fetch_add(1);
    wasGone_ = gone;
    return !gone && inner_.poll(t, out);
  }
  void sendForce(double t, const Vec3& f) override {
    EXPECT_FALSE(t >= from_ && t < to_) << "force sent to a lost device";
    inner_.sendForce(t, f);
  }
  double duration() const override { return inner_.duration(); }
  std::uint64_t lostEvents() const override { return lost_.load(); }

 private:
  Device& inner_;
  double from_, to_;
  bool wasGone_ = false;
  std::atomic<std::uint64_t> lost_{0};
};

TEST(SimulatorDeterministic, DeviceLossGivesZeroForceAndTheRunCarriesOn) {
  ScriptedDevice inner(drillDown(3.0, 0.3, 1.0, 0));
  FlakyDevice dev(inner, 0.5, 0.6);
  Simulator sim(cube(), dev, testConfig());
  const SimulationStats s = sim.runDeterministic();
  EXPECT_EQ(s.ticks, 1000u);
  EXPECT_EQ(s.deviceLostEvents, 1u);
  EXPECT_NEAR(static_cast<double>(s.deviceLostTicks), 100.0, 1.0);
  double during = 0, after = 0;
  for (const auto& f : sim.forceLog()) {
    if (f.t >= 0.5 && f.t < 0.6) during = std::max(during, norm(f.force));
    if (f.t > 0.7) after = std::max(after, norm(f.force));
  }
  EXPECT_EQ(during, 0.0);
  EXPECT_GT(after, 0.5);  // back in contact after the device returned
}

TEST(SimulatorDeterministic, StaleContactFadesOut) {
  // Collision updates every 100 ms: older than 50 ms + 20 ms fade -> zero force in between.
  ScriptedDevice dev(drillDown(4.0, 0.05, 0.5, 0));
  SimulatorConfig c = testConfig();
  c.collisionHz = 10;
  Simulator sim(cube(), dev, c);
  const SimulationStats s = sim.runDeterministic();
  EXPECT_GT(s.staleTicks, 100u);
  bool sawFresh = false, sawFaded = false;
  for (const auto& f : sim.forceLog()) {
    const double age = std::fmod(f.t + 1e-9, 0.1);
    if (f.t > 0.1 && age < 0.04 && norm(f.force) > 0.5) sawFresh = true;
    if (f.t > 0.1 && age > 0.075) {
      EXPECT_EQ(norm(f.force), 0.0) << f.t;
      sawFaded = true;
    }
  }
  EXPECT_TRUE(sawFresh);
  EXPECT_TRUE(sawFaded);
}

TEST(Simulator, RejectsBadSettings) {
  VirtualDevice dev;
  SimulatorConfig c = testConfig();
  c.hapticHz = 50;
  EXPECT_THROW(Simulator(cube(3), dev, c), InputError);
  c = testConfig();
  c.tool.burrRadiusMm = 9;
  EXPECT_THROW(Simulator(cube(3), dev, c), InputError);
}

TEST(SimulatorRealThreads, DrillsWithinLimitsAndTheHapticLoopNeverAllocates) {
  ScriptedDevice dev(drillDown(2.5, 0.6, 1.0));
  SimulatorConfig c = testConfig();
  std::uint64_t atEnter = 0, atExit = 0;
  c.onHapticLoopEnter = [&] { atEnter = testing::threadAllocations(); };
  c.onHapticLoopExit = [&] { atExit = testing::threadAllocations(); };
  std::atomic<std::uint64_t> consumed{0};
  c.onChangedRoot = [&](std::uint32_t) { consumed.fetch_add(1, std::memory_order_relaxed); };
  Simulator sim(cube(), dev, c);
  const SimulationStats s = sim.run();
  EXPECT_GT(s.ticks, 0u);
  EXPECT_GT(s.collisionSteps, 0u);
  EXPECT_TRUE(s.allForcesFinite);
  EXPECT_LE(s.maxForceN, 3.0 * (1 + 1e-12));
  EXPECT_GT(s.erosionEvents, 0u);
  EXPECT_GT(s.removedVolumeMm3, 0.0);
  expectSitesOnTheDrillPath(sim.erosionSites(), 2.5);
  EXPECT_EQ(consumed.load(), s.changedRootsReceived);
  EXPECT_GT(s.changedRootsReceived, 0u);
  EXPECT_EQ(atExit, atEnter) << "the haptic loop allocated";
  const std::string json = statsToJson(s);
  EXPECT_NE(json.find("\"achieved_hz\""), std::string::npos);
  EXPECT_NE(json.find("\"removed_volume_mm3\""), std::string::npos);
}

TEST(SimulatorRealThreads, VirtualDeviceMovedAndUnpluggedByAnotherThread) {
  VirtualDevice dev(2.0);
  dev.setPose({0, 0, 8}, {0, 0, 1});
  SimulatorConfig c = testConfig();
  c.durationS = 0.8;
  c.hapticHz = 2000;
  std::uint64_t atEnter = 0, atExit = 0;
  c.onHapticLoopEnter = [&] { atEnter = testing::threadAllocations(); };
  c.onHapticLoopExit = [&] { atExit = testing::threadAllocations(); };
  Simulator sim(cube(3), dev, c);
  std::atomic<bool> done{false};
  std::thread mover([&] {
    for (int i = 0; i < 70 && !done.load(); ++i) {
      dev.setPose({0, 0, 8.0 - 0.08 * i}, {0, 0, 1});
      if (i == 30) dev.setConnected(false);
      if (i == 40) dev.setConnected(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const SimulationStats s = sim.run();
  done.store(true);
  mover.join();
  EXPECT_TRUE(s.allForcesFinite);
  EXPECT_LE(s.maxForceN, 2.0 * (1 + 1e-12));
  EXPECT_DOUBLE_EQ(s.forceLimitN, 2.0);
  EXPECT_GE(s.deviceLostEvents, 1u);
  EXPECT_LE(norm(dev.lastForce()), 2.0 * (1 + 1e-12));
  EXPECT_EQ(atExit, atEnter);
}

TEST(SimulatorRealThreads, RecordingDecoratorInTheLoop) {
  const std::string out = std::string(TETDRILL_TEST_OUTPUT) + "/sim_record.csv";
  RecordingDevice dev(std::make_unique<ScriptedDevice>(drillDown(4.0, 0.3, 0.4)), out);
  SimulatorConfig c = testConfig();
  std::uint64_t atEnter = 0, atExit = 0;
  c.onHapticLoopEnter = [&] { atEnter = testing::threadAllocations(); };
  c.onHapticLoopExit = [&] { atExit = testing::threadAllocations(); };
  Simulator sim(cube(3), dev, c);
  const SimulationStats s = sim.run();
  EXPECT_EQ(atExit, atEnter);
  EXPECT_EQ(dev.written() + dev.dropped(), s.ticks);
  ScriptedDevice replay(out);
  EXPECT_EQ(replay.rows().size(), dev.written());
}

}  // namespace
}  // namespace tetdrill::haptics

namespace tetdrill::haptics {
namespace {

TEST(SimulatorRealThreads, RunsUntilStoppedWithInfiniteDuration) {
  VirtualDevice dev;
  dev.setPose({0, 0, 4.5}, {0, 0, 1}, 0);
  SimulatorConfig c = testConfig();
  c.durationS = std::numeric_limits<double>::infinity();
  Simulator sim(cube(3), dev, c);
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    sim.stop();
  });
  const SimulationStats s = sim.run();
  stopper.join();
  EXPECT_GT(s.ticks, 0u);
  EXPECT_GT(s.maxForceN, 0.0);  // the burr sits 2 mm into the cube: it is pushed out
  EXPECT_LE(s.maxForceN, 3.0 * (1 + 1e-12));
  EXPECT_THROW(sim.runDeterministic(), InputError);
}

}  // namespace
}  // namespace tetdrill::haptics

namespace tetdrill::haptics {
namespace {

TEST(SimulatorDeterministic, ForceFollowsTheDeviceBetweenCollisionUpdates) {
  // Not spinning, pushing into the top face at 2 mm/s with collision updates every 40 ms: the
  // force must grow tick by tick (plane extrapolation), not step every 40 ms.
  std::vector<DeviceSample> rows(2);
  rows[0].t = 0.0;
  rows[0].position = {0.3, -0.2, 6.4};
  rows[0].buttons = 0;
  rows[1] = rows[0];
  rows[1].t = 1.0;
  rows[1].position[2] = 4.4;
  ScriptedDevice dev(rows);
  SimulatorConfig c = testConfig();
  c.collisionHz = 25;
  c.haptic.dampingNsPerMm = 0.0;
  Simulator sim(cube(3), dev, c);
  sim.runDeterministic();
  int increasing = 0, flat = 0;
  const auto& log = sim.forceLog();
  for (std::size_t i = 1; i < log.size(); ++i) {
    if (log[i].t < 0.2 || log[i].t > 0.9) continue;  // in contact, never clamped (< 1.7 N)
    const double a = norm(log[i - 1].force), b = norm(log[i].force);
    ASSERT_GT(b, 0.0);
    if (b > a + 1e-9) ++increasing;
    if (std::abs(b - a) <= 1e-12) ++flat;
  }
  EXPECT_GT(increasing, 600);
  EXPECT_LT(flat, 30);
}

}  // namespace
}  // namespace tetdrill::haptics

namespace tetdrill::haptics {
namespace {

TEST(SimulatorRealThreads, AnErrorInTheConsumerStopsTheRunCleanly) {
  ScriptedDevice dev(drillDown(3.0, 0.3, 2.0));
  SimulatorConfig c = testConfig();
  c.onChangedRoot = [](std::uint32_t) { throw std::runtime_error("renderer failed"); };
  Simulator sim(cube(3), dev, c);
  try {
    sim.run();
    FAIL() << "expected an error";
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("renderer failed"), std::string::npos);
  }
}

}  // namespace
}  // namespace tetdrill::haptics

namespace tetdrill::haptics {
namespace {

TEST(SimulatorRealThreads, ConsumerReceivesTheSurfacesOfChangedRoots) {
  ScriptedDevice dev(drillDown(3.0, 0.4, 0.8));
  SimulatorConfig c = testConfig();
  // Per root, the count of its triangles per render cell (consumer thread, read after run()).
  struct Count final : core::VisibleTriangleSink {
    std::array<std::size_t, 64> n{};
    void add(const core::VisibleTriangle& t) override { ++n[t.cell]; }
  };
  const core::HierarchicalMesh initial = cube(3);
  std::map<std::uint32_t, std::array<std::size_t, 64>> cells;
  std::uint64_t received = 0;
  c.onStepSurface = [&](std::unique_ptr<StepSurface> s) {
    for (const StepSurface::Root& r : s->roots) {
      if (cells.find(r.root) == cells.end()) {  // what a renderer showed before: the start
        Count before;
        initial.forEachVisibleTriangle(r.root, core::kAllRenderCells, before);
        cells[r.root] = before.n;
      }
      auto& n = cells[r.root];
      for (int k = 0; k < 64; ++k)
        if ((r.cells >> k) & 1u) n[k] = 0;
      for (std::uint32_t i = 0; i < r.count; ++i) ++n[s->triangles[r.first + i].cell];
    }
    ++received;
  };
  Simulator sim(cube(3), dev, c);
  const SimulationStats s = sim.run();
  ASSERT_GT(s.erosionEvents, 0u);
  EXPECT_EQ(received, s.surfacesPublished);
  EXPECT_EQ(s.surfacesDropped, 0u);
  ASSERT_FALSE(cells.empty());
  // The start plus the published cells is the mesh now, cell by cell.
  for (const auto& [root, n] : cells) {
    Count now;
    sim.mesh().forEachVisibleTriangle(root, core::kAllRenderCells, now);
    EXPECT_EQ(n, now.n) << "root " << root;
  }
}

}  // namespace
}  // namespace tetdrill::haptics
