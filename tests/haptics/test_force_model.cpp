// SPDX-License-Identifier: AGPL-3.0-or-later
// Force loop logic with a virtual clock: extrapolation, fade-out on stale data, clamping, device
// loss and the pressure threshold for erosion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tetdrill/haptics/force_model.h"

namespace tetdrill::haptics {
namespace {

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

ContactSnapshot planeContact(double depth, double computedAt = 0.0) {
  ContactSnapshot c;
  c.sequence = 1;
  c.computedAtS = computedAt;
  c.toolPosition = {0, 0, 0};
  c.active = true;
  c.normal = {0, 0, 1};
  c.depthMm = depth;
  return c;
}

HapticParams params() {
  HapticParams p;
  p.stiffnessNPerMm = 1.0;
  p.dampingNsPerMm = 0.0;
  p.forceLimitN = 3.0;
  return p;
}

// Shaft contact: a penalty spring along the face normal like the burr's, extrapolated with the
// burr's motion and, when a 6-DoF handpiece turns, with the point's lever arm along the shaft.
TEST(ForceModel, ShaftContactFollowsTranslationAndRotationOfTheHandpiece) {
  HapticController hc(params());
  ContactSnapshot c;
  c.sequence = 1;
  c.passive = true;
  c.passiveNormal = {1, 0, 0};  // the wall pushes the shaft towards +x
  c.passiveDepthMm = 0.5;
  c.passiveAlongMm = 10.0;  // the touching point is 10 mm up the shaft
  c.toolAxis = {0, 0, 1};
  // Unchanged pose: 0.5 mm * 1 N/mm along +x; the burr spring (pressure) stays zero.
  ForceOutput f = hc.tick(0.001, {0, 0, 0}, true, c);
  EXPECT_NEAR(f.force[0], 0.5, 1e-12);
  EXPECT_EQ(f.pressureN, 0.0);
  // The burr moved 0.2 mm towards the wall (-x): 0.7 mm.
  f = hc.tick(0.002, {-0.2, 0, 0}, true, c);
  EXPECT_NEAR(f.force[0], 0.7, 1e-12);
  // Turning the handle 0.02 rad towards the wall about the burr: the point 10 mm up moves
  // 10 * sin(0.02) in -x, so 0.5 + 0.19999 mm.
  const Vec3 tilted{-std::sin(0.02), 0, std::cos(0.02)};
  f = hc.tick(0.003, {0, 0, 0}, true, c, {}, &tilted);
  EXPECT_NEAR(f.force[0], 0.5 + 10.0 * std::sin(0.02), 1e-12);
  // Turned away: the point leaves the wall, no force; without an axis the old behaviour.
  const Vec3 away{std::sin(0.1), 0, std::cos(0.1)};
  EXPECT_EQ(norm(hc.tick(0.004, {0, 0, 0}, true, c, {}, &away).force), 0.0);
  EXPECT_NEAR(hc.tick(0.005, {0, 0, 0}, true, c).force[0], 0.5, 1e-12);
  // Deep enough, it is clamped to the limit like any other force.
  c.passiveDepthMm = 10.0;
  f = hc.tick(0.006, {0, 0, 0}, true, c);
  EXPECT_NEAR(norm(f.force), 3.0, 1e-12);
  EXPECT_TRUE(f.clamped);
}

TEST(ForceModel, ExtrapolatesTheContactPlaneBetweenCollisionUpdates) {
  HapticController hc(params());
  const ContactSnapshot c = planeContact(1.0);
  // Device moved 0.5 mm further in since the collision step: depth 1.5.
  ForceOutput f = hc.tick(0.001, {0.3, -0.2, -0.5}, true, c);
  EXPECT_NEAR(f.depthMm, 1.5, 1e-12);
  EXPECT_NEAR(f.force[2], 1.5, 1e-12);
  EXPECT_NEAR(f.force[0], 0.0, 1e-12);
  EXPECT_NEAR(f.pressureN, 1.5, 1e-12);
  // Tangential motion does not change the depth; moving out past the plane releases.
  f = hc.tick(0.002, {2.0, 1.0, -0.5}, true, c);
  EXPECT_NEAR(f.force[2], 1.5, 1e-12);
  f = hc.tick(0.003, {0, 0, 1.2}, true, c);
  EXPECT_EQ(norm(f.force), 0.0);
  EXPECT_EQ(f.pressureN, 0.0);
}

TEST(ForceModel, NoContactNoForce) {
  HapticController hc(params());
  ContactSnapshot none;  // sequence 0: nothing computed yet
  EXPECT_EQ(norm(hc.tick(0.0, {0, 0, -3}, true, none).force), 0.0);
  ContactSnapshot away;
  away.sequence = 4;
  EXPECT_EQ(norm(hc.tick(0.001, {0, 0, -3}, true, away).force), 0.0);
}

TEST(ForceModel, ClampsToTheDeviceMaximumKeepingTheDirection) {
  HapticController hc(params());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10, 10);
  int clamped = 0;
  for (int i = 0; i < 2000; ++i) {
    ContactSnapshot c = planeContact(u(rng) * 0.5, 0.001 * i);
    c.normal = {u(rng), u(rng), u(rng)};
    const double n = norm(c.normal);
    for (auto& x : c.normal) x /= n;
    c.passive = i % 2 == 0;
    c.passiveNormal = {0, 1, 0};
    c.passiveDepthMm = u(rng);
    const ForceOutput f = hc.tick(0.001 * i, {u(rng), u(rng), u(rng)}, true, c);
    ASSERT_LE(norm(f.force), 3.0 * (1 + 1e-12)) << i;
    if (f.clamped) {
      ++clamped;
      EXPECT_GT(f.unclampedN, 3.0);
      EXPECT_NEAR(norm(f.force), 3.0, 1e-9);
    }
  }
  EXPECT_GT(clamped, 100);
}

TEST(ForceModel, FadesToZeroWhenContactDataIsStale) {
  HapticParams p = params();
  p.staleAfterS = 0.050;
  p.fadeS = 0.020;
  HapticController hc(p);
  const ContactSnapshot c = planeContact(1.0, /*computedAt=*/0.0);
  double prev = 1e9;
  for (int ms = 0; ms <= 100; ++ms) {
    const double t = ms * 0.001;
    const ForceOutput f = hc.tick(t, {0, 0, 0}, true, c);
    const double m = norm(f.force);
    if (ms <= 50) {
      EXPECT_NEAR(m, 1.0, 1e-12) << ms;
    } else if (ms >= 70) {
      EXPECT_EQ(m, 0.0) << ms;
    } else {
      EXPECT_LT(m, 1.0);
      EXPECT_NEAR(m, 1.0 - (t - 0.05) / 0.02, 1e-9) << ms;
    }
    EXPECT_LE(m, prev + 1e-12);  // monotone fade
    prev = m;
  }
  // Fresh data restores the force at once.
  EXPECT_NEAR(norm(hc.tick(0.101, {0, 0, 0}, true, planeContact(1.0, 0.1)).force), 1.0, 1e-12);
}

TEST(ForceModel, DeviceLossGivesZeroForce) {
  HapticController hc(params());
  const ContactSnapshot c = planeContact(2.0);
  EXPECT_GT(norm(hc.tick(0.0, {0, 0, 0}, true, c).force), 0.0);
  const ForceOutput lost = hc.tick(0.001, {0, 0, 0}, false, c);
  EXPECT_EQ(norm(lost.force), 0.0);
  EXPECT_EQ(lost.pressureN, 0.0);
  // Back again: force resumes, and the velocity estimate restarted (no damping spike from the gap).
  HapticParams p = params();
  p.dampingNsPerMm = 0.1;
  HapticController hd(p);
  hd.tick(0.0, {0, 0, 0}, true, c);
  hd.tick(0.001, {0, 0, 0}, false, c);
  const ForceOutput back = hd.tick(0.002, {0, 0, -0.5}, true, c);
  EXPECT_NEAR(norm(back.force), 2.5, 1e-12);
}

TEST(ForceModel, DampingResistsMotionIntoTheSurfaceOnly) {
  HapticParams p = params();
  p.dampingNsPerMm = 0.01;
  p.velocityFilter = 1.0;
  HapticController in(p), out(p);
  const ContactSnapshot c = planeContact(1.0);
  in.tick(0.000, {0, 0, 0.0}, true, c);
  const ForceOutput fin = in.tick(0.001, {0, 0, -0.1}, true, c);  // 100 mm/s inwards
  EXPECT_NEAR(fin.force[2], 1.1 + 0.01 * 100.0, 1e-9);
  out.tick(0.000, {0, 0, -0.2}, true, c);
  const ForceOutput fout = out.tick(0.001, {0, 0, -0.1}, true, c);  // moving out
  EXPECT_NEAR(fout.force[2], 1.1, 1e-9);
}

TEST(ForceModel, NonFiniteInputNeverCommandsAForce) {
  HapticController hc(params());
  ContactSnapshot c = planeContact(std::numeric_limits<double>::quiet_NaN());
  const ForceOutput f = hc.tick(0.0, {0, 0, 0}, true, c);
  EXPECT_TRUE(std::isfinite(norm(f.force)));
  ContactSnapshot inf = planeContact(std::numeric_limits<double>::infinity());
  const ForceOutput g = hc.tick(0.001, {0, 0, 0}, true, inf);
  EXPECT_EQ(norm(g.force), 0.0);
}

TEST(ErosionDrive, PressureThresholdAndSpin) {
  ErosionDriveParams p;
  p.pressureThresholdN = 0.5;
  p.joulesPerNewtonSecond = 2.0;
  EXPECT_EQ(erosionEnergy(p, true, 0.49, 0.01), 0.0);
  EXPECT_EQ(erosionEnergy(p, false, 3.0, 0.01), 0.0);
  EXPECT_EQ(erosionEnergy(p, true, 3.0, 0.0), 0.0);
  EXPECT_NEAR(erosionEnergy(p, true, 0.5, 0.01), 0.01, 1e-15);
  EXPECT_NEAR(erosionEnergy(p, true, 2.0, 0.01), 0.04, 1e-15);
  EXPECT_EQ(erosionEnergy(p, true, std::numeric_limits<double>::quiet_NaN(), 0.01), 0.0);
}

}  // namespace
}  // namespace tetdrill::haptics
