// SPDX-License-Identifier: AGPL-3.0-or-later
// Time that can fail (issue 14): the real haptic loop reaches at least half its 1 kHz target and
// the collision thread at least 50 Hz over 2 s (an order-of-magnitude guard, not a benchmark);
// and the allocation counter of the haptic loop has a positive control (an allocation made on
// purpose inside the loop is counted, and the hooks are shown to run).
//
// To see the rate guard fail, slow the loop down on purpose:
//   TETDRILL_TEST_HAPTIC_SLOWDOWN=10 tetdrill_haptics_tests --gtest_filter='TimingGuards.*Rate*'
// makes every tick take ten periods (the device's poll busy-waits), and the test fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <memory>

#include "alloc_counter.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/haptics/timing.h"

namespace tetdrill::haptics {
namespace {

core::HierarchicalMesh cube() {
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  return core::HierarchicalMesh(std::move(m), core::ErosionParams{4});
}

// Holds the burr in contact with the cube's top face (z = 5) for `seconds`, so that both loops
// do real work; optionally makes each poll take `slowdown` haptic periods, or allocate.
class TimedDevice final : public Device {
 public:
  TimedDevice(double seconds, double slowdown, bool allocate)
      : seconds_(seconds), slowdown_(slowdown), allocate_(allocate) {}
  std::string name() const override { return "timed"; }
  double forceLimitN() const override { return 3.0; }
  double duration() const override { return seconds_; }
  bool poll(double t, DeviceSample& out) override {
    if (slowdown_ > 1.0) {
      const std::int64_t until = monotonicNs() + static_cast<std::int64_t>((slowdown_ - 1.0) * 1e6);
      while (monotonicNs() < until) {
      }
    }
    if (allocate_) sink_ = std::make_unique<int>(static_cast<int>(t * 1000.0));  // on purpose
    out.t = t;
    out.position = {0.3, -0.2, 6.0};  // burr bottom 0.5 mm into the top face
    out.buttons = 0;
    return true;
  }
  void sendForce(double, const Vec3&) override {}

 private:
  double seconds_, slowdown_;
  bool allocate_;
  std::unique_ptr<int> sink_;
};

SimulatorConfig config() {
  SimulatorConfig c;
  c.hapticHz = 1000;
  c.collisionHz = 250;
  c.tool.burrRadiusMm = 1.5;
  c.tool.shaftLengthMm = 10.0;
  c.realtimePriority = true;
  return c;
}

TEST(TimingGuards, RealHapticLoopReachesHalfItsRateAndCollisionFiftyHz) {
  double slowdown = 1.0;
  if (const char* s = std::getenv("TETDRILL_TEST_HAPTIC_SLOWDOWN")) slowdown = std::atof(s);
  TimedDevice dev(2.0, slowdown, false);
  Simulator sim(cube(), dev, config());
  const SimulationStats s = sim.run();
  // With SCHED_FIFO the loop keeps its deadlines on a loaded machine: 500 Hz is a safe floor.
  // Without it a loaded machine can hold the thread off for whole time slices; 250 Hz is still
  // trusted there (and still fails a tenfold slowdown, 100 Hz).
  const double hapticFloor = s.realtimePriority ? 500.0 : 250.0;
  if (!s.realtimePriority) {
    std::cout << "[ NOTE ] SCHED_FIFO is not available here: the haptic thread ran at normal "
                 "priority, so the bound is "
              << hapticFloor << " Hz instead of 500 Hz\n";
  }
  std::cout << "[ RATE ] haptic " << s.achievedHz << " Hz of " << s.targetHz
            << " (SCHED_FIFO: " << (s.realtimePriority ? "yes" : "no") << "), collision "
            << s.collisionHz << " Hz of 250, over " << s.durationS << " s, slowdown " << slowdown
            << "\n";
  EXPECT_GE(s.durationS, 1.9);
  EXPECT_GE(s.achievedHz, hapticFloor) << "the haptic loop is an order of magnitude too slow";
  EXPECT_GE(s.collisionHz, 50.0) << "the collision thread is an order of magnitude too slow";
  EXPECT_GT(s.maxForceN, 0.1);  // it was in contact: the collision thread did real work
}

TEST(TimingGuards, AnAllocationOnTheHapticThreadIsCounted) {
  // Positive control of the counter that test_simulator.cpp uses to prove the loop allocates
  // nothing: here poll() allocates once per tick, and the count between the hooks shows it.
  TimedDevice dev(0.3, 1.0, true);
  SimulatorConfig c = config();
  c.realtimePriority = false;
  bool entered = false, exited = false;
  std::uint64_t atEnter = 0, atExit = 0;
  c.onHapticLoopEnter = [&] {
    entered = true;
    atEnter = testing::threadAllocations();
  };
  c.onHapticLoopExit = [&] {
    exited = true;
    atExit = testing::threadAllocations();
  };
  Simulator sim(cube(), dev, c);
  const SimulationStats s = sim.run();
  ASSERT_TRUE(entered && exited) << "the loop hooks did not run";
  ASSERT_GT(s.ticks, 10u);
  EXPECT_GE(atExit - atEnter, s.ticks) << "deliberate allocations were not counted";
  // And the same device without the allocation: nothing counted.
  TimedDevice quiet(0.3, 1.0, false);
  entered = exited = false;
  Simulator sim2(cube(), quiet, c);
  (void)sim2.run();
  ASSERT_TRUE(entered && exited);
  EXPECT_EQ(atExit, atEnter);
}

}  // namespace
}  // namespace tetdrill::haptics
