// SPDX-License-Identifier: AGPL-3.0-or-later
// Simulator::live(): the telemetry a GUI reads while the three threads run (the device's pose,
// the force within the limit, counters that only grow) and takeMesh() after the run. The
// real-thread tests read live() from another thread while run() runs, so the TSan build checks
// the hand-off; none asserts on timing (waits are bounded by a generous deadline only).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "alloc_counter.h"
#include "simulator_test_config.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {
namespace {

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

core::HierarchicalMesh cube() {
  core::TetMesh m = core::makeCube12(10.0);  // top face at z = 5
  core::validateAndOrient(m, "cube12");
  return core::HierarchicalMesh(std::move(m), core::ErosionParams{4});
}

TEST(LiveTelemetry, DeterministicRunEndsWithTheLastPublishedState) {
  DeviceSample a;
  a.position = {0.3, -0.2, 8.0};
  DeviceSample b = a;
  b.t = 0.8;
  b.position = {0.3, -0.2, 2.5};
  DeviceSample c = b;
  c.t = 1.2;
  ScriptedDevice dev({a, b, c});
  Simulator sim(cube(), dev, testConfig());
  const LiveTelemetry before = sim.live();
  EXPECT_EQ(before.ticks, 0u);
  const SimulationStats s = sim.runDeterministic();
  const LiveTelemetry l = sim.live();
  // Published every kLiveEveryTicks ticks, the first tick included.
  EXPECT_LE(l.ticks, s.ticks);
  EXPECT_GT(l.ticks + Simulator::kLiveEveryTicks, s.ticks);
  EXPECT_EQ((l.ticks - 1) % Simulator::kLiveEveryTicks, 0u);
  EXPECT_NEAR(l.t, static_cast<double>(l.ticks - 1) / 1000.0, 1e-9);
  // The script holds its last row: the pose is exact.
  EXPECT_DOUBLE_EQ(l.toolPosition[0], 0.3);
  EXPECT_DOUBLE_EQ(l.toolPosition[1], -0.2);
  EXPECT_DOUBLE_EQ(l.toolPosition[2], 2.5);
  EXPECT_TRUE(l.spinning);
  EXPECT_TRUE(l.deviceOk);
  EXPECT_TRUE(l.contact);
  EXPECT_GT(norm(l.forceN), 0.1);
  EXPECT_LE(norm(l.forceN), s.forceLimitN * (1 + 1e-12));
  // The virtual clock makes the rates exact.
  EXPECT_NEAR(l.hapticHz, 1000.0, 1e-6);
  EXPECT_NEAR(l.collisionHz, 200.0, 5.0);
  EXPECT_EQ(l.collisionSteps, s.collisionSteps);
  EXPECT_EQ(l.erosionEvents, s.erosionEvents);
  EXPECT_GT(l.removedVolumeMm3, 0.5);
  EXPECT_DOUBLE_EQ(l.removedVolumeMm3, s.removedVolumeMm3);
  // The mesh comes back out with the drilled hole.
  const double remaining = sim.mesh().remainingVolumeMm3();
  const core::HierarchicalMesh m = sim.takeMesh();
  EXPECT_DOUBLE_EQ(m.remainingVolumeMm3(), remaining);
  EXPECT_NEAR(m.initialVolumeMm3() - m.remainingVolumeMm3(), s.removedVolumeMm3, 1e-6);
}

// Waits (bounded) until pred(live()) holds; returns the last telemetry read.
template <typename Pred>
LiveTelemetry waitFor(const Simulator& sim, Pred pred, bool& ok) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  LiveTelemetry l = sim.live();
  while (!pred(l) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    l = sim.live();
  }
  ok = pred(l);
  return l;
}

TEST(LiveTelemetryRealThreads, AnotherThreadSeesThePoseTheForceAndGrowingCounters) {
  VirtualDevice dev(2.5);
  dev.setPose({0.0, 0.0, 9.0}, {0, 0, 1}, 0);  // above the cube, not spinning
  SimulatorConfig c = testConfig();
  c.durationS = std::numeric_limits<double>::infinity();
  std::uint64_t atEnter = 0, atExit = 0;
  c.onHapticLoopEnter = [&] { atEnter = testing::threadAllocations(); };
  c.onHapticLoopExit = [&] { atExit = testing::threadAllocations(); };
  Simulator sim(cube(), dev, c);
  SimulationStats s;
  std::thread runner([&] { s = sim.run(); });

  bool ok = false;
  LiveTelemetry l = waitFor(
      sim, [](const LiveTelemetry& x) { return x.ticks > 0 && x.toolPosition[2] == 9.0; }, ok);
  EXPECT_TRUE(ok) << "live() never showed the device's first pose";
  EXPECT_FALSE(l.contact);
  EXPECT_EQ(norm(l.forceN), 0.0);
  // Pressed 2 mm into the top face: contact, a force up to the limit, the counters grow.
  dev.setPose({0.5, 0.5, 4.5}, {0, 0, 1}, 0);
  std::uint64_t lastTicks = l.ticks, lastSteps = l.collisionSteps;
  l = waitFor(
      sim,
      [&](const LiveTelemetry& x) {
        EXPECT_GE(x.ticks, lastTicks);
        EXPECT_GE(x.collisionSteps, lastSteps);
        EXPECT_LE(norm(x.forceN), 2.5 * (1 + 1e-12));
        lastTicks = x.ticks;
        lastSteps = x.collisionSteps;
        return x.toolPosition[2] == 4.5 && x.contact && norm(x.forceN) > 0.1;
      },
      ok);
  EXPECT_TRUE(ok) << "no contact force seen through live()";
  EXPECT_DOUBLE_EQ(l.toolPosition[0], 0.5);
  EXPECT_DOUBLE_EQ(l.toolAxis[2], 1.0);
  EXPECT_FALSE(l.spinning);
  EXPECT_TRUE(l.deviceOk);
  const std::uint64_t ticksThen = l.ticks;
  l = waitFor(
      sim,
      [&](const LiveTelemetry& x) {
        return x.ticks > ticksThen + 50 && x.hapticHz > 0 && x.collisionHz > 0;
      },
      ok);
  EXPECT_TRUE(ok) << "ticks or rates did not advance";
  // Unplugged: live() says so.
  dev.setConnected(false);
  l = waitFor(
      sim, [](const LiveTelemetry& x) { return !x.deviceOk; }, ok);
  EXPECT_TRUE(ok) << "device loss not reported";
  EXPECT_EQ(norm(l.forceN), 0.0);
  sim.stop();
  runner.join();
  EXPECT_EQ(atExit, atEnter) << "the haptic loop allocated";
  const LiveTelemetry end = sim.live();
  EXPECT_LE(end.ticks, s.ticks);
  EXPECT_GT(end.ticks + Simulator::kLiveEveryTicks, s.ticks);
  EXPECT_LE(s.maxForceN, 2.5 * (1 + 1e-12));
  EXPECT_EQ(s.erosionEvents, 0u);  // never spun
  EXPECT_EQ(end.removedVolumeMm3, 0.0);
}

TEST(LiveTelemetryRealThreads, ScriptedDrillingReportsRemovedVolumeWhileRunning) {
  DeviceSample a;
  a.position = {0.3, -0.2, 8.0};
  DeviceSample b = a;
  b.t = 0.6;
  b.position = {0.3, -0.2, 2.5};
  DeviceSample c = b;
  c.t = 1.0;
  ScriptedDevice dev({a, b, c});
  SimulatorConfig cfg = testConfig();
  std::atomic<std::uint64_t> surfaces{0};
  cfg.onStepSurface = [&](std::unique_ptr<StepSurface>) { surfaces.fetch_add(1); };
  Simulator sim(cube(), dev, cfg);
  std::atomic<bool> done{false};
  SimulationStats s;
  std::thread runner([&] {
    s = sim.run();
    done.store(true);
  });
  double maxSeen = 0.0, lastRemoved = 0.0;
  std::uint64_t reads = 0;
  while (!done.load()) {
    const LiveTelemetry l = sim.live();
    EXPECT_GE(l.removedVolumeMm3, lastRemoved);  // erosion only removes
    EXPECT_LE(norm(l.forceN), 3.0 * (1 + 1e-12));
    EXPECT_TRUE(std::isfinite(l.toolPosition[2]));
    lastRemoved = l.removedVolumeMm3;
    maxSeen = std::max(maxSeen, l.removedVolumeMm3);
    ++reads;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  runner.join();
  EXPECT_GT(reads, 0u);
  EXPECT_GT(s.removedVolumeMm3, 0.0);
  EXPECT_GT(surfaces.load(), 0u);
  EXPECT_LE(maxSeen, s.removedVolumeMm3 + 1e-9);
  EXPECT_DOUBLE_EQ(sim.live().removedVolumeMm3, s.removedVolumeMm3);
  const core::HierarchicalMesh m = sim.takeMesh();
  EXPECT_NEAR(m.initialVolumeMm3() - m.remainingVolumeMm3(), s.removedVolumeMm3, 1e-6);
}

}  // namespace
}  // namespace tetdrill::haptics
