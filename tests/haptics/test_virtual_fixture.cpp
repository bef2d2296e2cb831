// SPDX-License-Identifier: AGPL-3.0-or-later
// The virtual fixture around structures at risk: analytic force inside the margin of a sphere,
// the clamp to the fixture and device limits, no fading with stale contact data, and the
// simulator's haptic loop with a structure (within the limit, never allocating, the collision
// thread sees every burr step).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>

#include "alloc_counter.h"
#include "tetdrill/core/distance_field.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/force_model.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/haptics/virtual_fixture.h"

namespace tetdrill::haptics {
namespace {

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Exact signed distance to a sphere (centre c, radius r) on an axis-aligned grid around c.
core::Structure sphereStructure(const Vec3& c, double r, double margin) {
  core::FieldGrid g;
  g.size = {81, 81, 81};
  g.spacing = {0.25, 0.25, 0.25};
  g.origin = {c[0] - 10, c[1] - 10, c[2] - 10};
  std::vector<float> v(g.size[0] * g.size[1] * g.size[2]);
  for (std::size_t k = 0; k < 81; ++k)
    for (std::size_t j = 0; j < 81; ++j)
      for (std::size_t i = 0; i < 81; ++i) {
        const Vec3 p{g.origin[0] + 0.25 * i, g.origin[1] + 0.25 * j, g.origin[2] + 0.25 * k};
        v[i + 81 * (j + 81 * k)] =
            static_cast<float>(norm({p[0] - c[0], p[1] - c[1], p[2] - c[2]}) - r);
      }
  core::Structure s;
  s.name = "nerve";
  s.label = 1;
  s.marginMm = margin;
  s.field = std::make_shared<core::DistanceField>(g, std::move(v));
  return s;
}

TEST(VirtualFixture, PushesAwayInsideTheMarginOnly) {
  const core::StructureMonitor m({sphereStructure({0, 0, 0}, 2.0, 1.0)});
  FixtureParams p;
  p.stiffnessNPerMm = 1.5;
  p.maxForceN = 10.0;
  // Burr radius 0.5 at x: burr distance x - 2.5.
  EXPECT_EQ(norm(fixtureForce(m, {3.6, 0, 0}, 0.5, p, 3.0)), 0.0);  // d = 1.1 > margin
  const Vec3 f = fixtureForce(m, {3.1, 0, 0}, 0.5, p, 3.0);         // d = 0.6
  EXPECT_NEAR(f[0], 1.5 * (1.0 - 0.6), 0.02);
  EXPECT_NEAR(f[1], 0.0, 0.05);  // the trilinear gradient on a grid line: a one-sided difference
  EXPECT_NEAR(f[2], 0.0, 0.05);
  const Vec3 g = fixtureForce(m, {0, -2.9, 0}, 0.5, p, 3.0);  // d = 0.4, along -y
  EXPECT_NEAR(g[1], -1.5 * 0.6, 0.03);
  const Vec3 h = fixtureForce(m, {0, 0, 2.3}, 0.5, p, 3.0);  // d = -0.2: inside, still out
  EXPECT_NEAR(h[2], 1.5 * 1.2, 0.03);
  // Clamped to the fixture's own maximum and to the device limit.
  p.stiffnessNPerMm = 100;
  p.maxForceN = 2.0;
  EXPECT_NEAR(norm(fixtureForce(m, {2.6, 0, 0}, 0.5, p, 3.0)), 2.0, 1e-9);
  EXPECT_NEAR(norm(fixtureForce(m, {2.6, 0, 0}, 0.5, p, 0.7)), 0.7, 1e-9);
  p.enabled = false;
  EXPECT_EQ(norm(fixtureForce(m, {2.6, 0, 0}, 0.5, p, 3.0)), 0.0);
}

TEST(VirtualFixture, ControllerClampsTheSumAndDoesNotFadeIt) {
  HapticParams hp;
  hp.forceLimitN = 3.0;
  HapticController c(hp);
  ContactSnapshot none;  // no collision result yet
  ForceOutput o = c.tick(0.0, {0, 0, 0}, true, none, {1.0, 0, 0});
  EXPECT_NEAR(o.force[0], 1.0, 1e-12);
  ContactSnapshot push;
  push.sequence = 1;
  push.computedAtS = 0.0;
  push.active = true;
  push.normal = {1, 0, 0};
  push.depthMm = 3.0;  // 2.4 N of spring
  o = c.tick(0.001, {0, 0, 0}, true, push, {2.0, 0, 0});
  EXPECT_TRUE(o.clamped);
  EXPECT_NEAR(norm(o.force), 3.0, 1e-9);
  // Stale contact: the spring fades, the fixture stays.
  o = c.tick(1.0, {0, 0, 0}, true, push, {0.5, 0, 0});
  EXPECT_EQ(o.fade, 0.0);
  EXPECT_NEAR(o.force[0], 0.5, 1e-12);
  // A lost device gets nothing.
  o = c.tick(1.001, {0, 0, 0}, false, push, {0.5, 0, 0});
  EXPECT_EQ(norm(o.force), 0.0);
}

TEST(VirtualFixture, SimulatorLoopStaysWithinTheLimitAndNeverAllocates) {
  // A sphere "nerve" of radius 1 at (0, 0, 7.5) above the cube12 (top face z = 5), so that every
  // force is the fixture's; the burr (radius 0.5) comes down the z axis from 12 to 9.2 mm: burr
  // distance z - 9, inside the 1 mm margin below z = 10.
  core::TetMesh mesh = core::makeCube12(10.0);
  core::validateAndOrient(mesh, "cube12");
  std::vector<DeviceSample> rows(3);
  rows[0].t = 0;
  rows[0].position = {0, 0, 12};
  rows[1].t = 0.6;
  rows[1].position = {0, 0, 9.2};
  rows[2] = rows[1];
  rows[2].t = 0.8;
  ScriptedDevice dev(rows, 3.0);
  SimulatorConfig cfg;
  cfg.tool.burrRadiusMm = 0.5;
  cfg.tool.shaftLengthMm = 10.0;
  cfg.haptic.forceLimitN = 1.2;
  cfg.fixture.stiffnessNPerMm = 5.0;  // would exceed the limit without the clamp
  cfg.fixture.maxForceN = 5.0;
  const std::vector<core::Structure> list{sphereStructure({0, 0, 7.5}, 1.0, 1.0)};
  cfg.structures = std::make_shared<const core::StructureMonitor>(list);
  core::StructureMonitor record(list);
  std::size_t steps = 0;
  cfg.onBurrStep = [&](const core::Capsule& b) { record.observe(steps++, b); };
  std::uint64_t atEnter = 0, atExit = 0;
  cfg.onHapticLoopEnter = [&] { atEnter = testing::threadAllocations(); };
  cfg.onHapticLoopExit = [&] { atExit = testing::threadAllocations(); };
  Simulator sim(core::HierarchicalMesh(std::move(mesh), core::ErosionParams{3}), dev, cfg);
  const SimulationStats s = sim.run();
  EXPECT_EQ(atExit, atEnter) << "the haptic loop allocated";
  EXPECT_TRUE(s.allForcesFinite);
  EXPECT_LE(s.maxForceN, 1.2 * (1 + 1e-12));
  EXPECT_NEAR(s.maxForceN, 1.2, 1e-9);  // 5 N/mm * 0.8 mm, clamped to the limit
  EXPECT_GT(s.clampedTicks, 0u);
  EXPECT_EQ(s.erosionEvents, 0u);
  EXPECT_GT(steps, 10u);
  // The recorded closest approach: burr at z = 9.2 -> 9.2 - 7.5 - 1 - 0.5 = 0.2 mm.
  EXPECT_NEAR(record.closest()[0].distanceMm, 0.2, 0.05);
  ASSERT_EQ(record.events().size(), 2u);
  EXPECT_EQ(record.events()[0].level, core::WarningLevel::Approaching);
  EXPECT_EQ(record.events()[1].level, core::WarningLevel::InsideMargin);
}

}  // namespace
}  // namespace tetdrill::haptics
