// SPDX-License-Identifier: AGPL-3.0-or-later
// Shaft contact end to end: a hand (a spring pulling the handpiece towards a scripted target, the
// device's force pushing it back) drives the shaft sideways into the wall of a cube while the
// burr, spinning, touches nothing. Every collision step, a slow brute-force oracle (point in any
// tet, distance to every boundary triangle) measures how deep each of the tool's sample points
// is. The shaft must stop at the surface within the stated tolerance, forces stay within the
// device limit, and the shaft removes no volume. A positive control without shaft contact shows
// that the oracle sees the shaft pass through.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "tetdrill/core/tool.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {
namespace {

Vec3 sub3(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double len3(const Vec3& a) { return std::sqrt(dot3(a, a)); }

double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub3(b, a);
  const double t = std::clamp(dot3(sub3(p, a), ab) / dot3(ab, ab), 0.0, 1.0);
  return len3(sub3(p, {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]}));
}

// Distance from p to triangle abc: to its plane when the projection falls inside, else to the
// nearest edge (written independently of core::closestPointOnTriangle).
double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross3(sub3(b, a), sub3(c, a));
  const double nl = len3(n);
  const double h = dot3(sub3(p, a), n) / nl;
  const Vec3 q{p[0] - h * n[0] / nl, p[1] - h * n[1] / nl, p[2] - h * n[2] / nl};
  const bool inside = dot3(cross3(sub3(b, a), sub3(q, a)), n) >= 0 &&
                      dot3(cross3(sub3(c, b), sub3(q, b)), n) >= 0 &&
                      dot3(cross3(sub3(a, c), sub3(q, c)), n) >= 0;
  if (inside) return std::abs(h);
  return std::min({pointSegmentDistance(p, a, b), pointSegmentDistance(p, b, c),
                   pointSegmentDistance(p, c, a)});
}

// The slow oracle: signed depth of p in a tet mesh (> 0 inside, < 0 outside: minus the distance).
class DepthOracle {
 public:
  explicit DepthOracle(const core::TetMesh& m) : m_(m) {
    std::map<std::array<std::uint32_t, 3>, int> count;
    for (const auto& t : m.tets)
      for (int f = 0; f < 4; ++f) {
        std::array<std::uint32_t, 3> k{};
        for (int j = 0, n = 0; j < 4; ++j)
          if (j != f) k[n++] = t[j];
        std::sort(k.begin(), k.end());
        ++count[k];
      }
    for (const auto& [k, c] : count)
      if (c == 1) boundary_.push_back(k);
  }
  [[nodiscard]] double depth(const Vec3& p) const {
    double d = 1e300;
    for (const auto& f : boundary_)
      d = std::min(d, pointTriangleDistance(p, m_.point(f[0]), m_.point(f[1]), m_.point(f[2])));
    return inside(p) ? d : -d;
  }

 private:
  [[nodiscard]] bool inside(const Vec3& p) const {
    for (const auto& t : m_.tets) {
      const Vec3 a = m_.point(t[0]), b = m_.point(t[1]), c = m_.point(t[2]), e = m_.point(t[3]);
      const double v = dot3(sub3(b, a), cross3(sub3(c, a), sub3(e, a)));
      const double v0 = dot3(sub3(b, p), cross3(sub3(c, p), sub3(e, p)));
      const double v1 = dot3(sub3(p, a), cross3(sub3(c, a), sub3(e, a)));
      const double v2 = dot3(sub3(b, a), cross3(sub3(p, a), sub3(e, a)));
      const double v3 = dot3(sub3(b, a), cross3(sub3(c, a), sub3(p, a)));
      const double s = v > 0 ? 1.0 : -1.0;
      if (s * v0 >= 0 && s * v1 >= 0 && s * v2 >= 0 && s * v3 >= 0) return true;
    }
    return false;
  }
  const core::TetMesh& m_;
  std::vector<std::array<std::uint32_t, 3>> boundary_;
};

// A surgeon's hand as a spring of stiffness kHand pulling the handpiece towards a scripted target
// (linear in time); the force the device commands pushes back. The handpiece follows with a
// first-order lag per tick (a mass-less, damped hand). Haptic thread only; no allocation.
class HandDevice final : public Device {
 public:
  // The handpiece turns from axisFrom to axisTo (a 6-DoF device) while it moves; the hand holds
  // the rotation rigidly (the device has no torque), only the translation yields.
  HandDevice(Vec3 from, Vec3 to, double moveS, double endS, Vec3 axisFrom, Vec3 axisTo,
             double kHand)
      : from_(from),
        to_(to),
        moveS_(moveS),
        endS_(endS),
        axisFrom_(axisFrom),
        axisTo_(axisTo),
        kHand_(kHand),
        x_(from) {}
  [[nodiscard]] std::string name() const override { return "hand"; }
  [[nodiscard]] double forceLimitN() const override { return 3.0; }
  bool poll(double t, DeviceSample& out) override {
    const double w = std::clamp(t / moveS_, 0.0, 1.0);
    for (int d = 0; d < 3; ++d) {
      const double target = from_[d] + w * (to_[d] - from_[d]);
      const double rest = target + force_[d] / kHand_;  // where hand and device force balance
      x_[d] += 0.05 * (rest - x_[d]);
    }
    out.t = t;
    out.position = x_;
    for (int d = 0; d < 3; ++d) out.axis[d] = axisFrom_[d] + w * (axisTo_[d] - axisFrom_[d]);
    const double n = len3(out.axis);
    for (double& a : out.axis) a /= n;
    out.buttons = kButtonSpin;  // spinning throughout: only the burr may erode
    return true;
  }
  void sendForce(double, const Vec3& f) override { force_ = f; }
  [[nodiscard]] bool finished(double t) const override { return t > endS_; }
  [[nodiscard]] double duration() const override { return endS_; }
  [[nodiscard]] const Vec3& position() const { return x_; }

 private:
  Vec3 from_, to_;
  double moveS_, endS_;
  Vec3 axisFrom_, axisTo_;
  double kHand_;
  Vec3 x_;
  Vec3 force_{};
};

struct WallRun {
  double maxShaftDepth = -1e300;  // deepest passive sample point over all steps (oracle), mm
  double finalShaftDepth = -1e300;
  double minBurrClearance = 1e300;  // burr centre distance to the bone minus its radius, mm
  double maxForce = 0.0;
  double removed = 0.0, volumeChange = 0.0;
  std::uint64_t erosionEvents = 0;
  double finalX = 0.0;
};

// Cube [-5,5]^3. The burr hangs 3 mm below the bottom face beside the +x wall; the shaft goes up
// along `axis`. The hand's target moves the tool by `pushMm` in -x, which would put the shaft's
// leading edge 2.5 mm into the wall.
WallRun pushShaftIntoWall(const Vec3& axis, bool shaftContact, const Vec3* turnTo = nullptr,
                          double startGapMm = 1.5, double pushMm = 2.5) {
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  const core::TetMesh root = m;
  const DepthOracle oracle(root);
  SimulatorConfig c;
  c.hapticHz = 1000;
  c.collisionHz = 200;
  c.tool.burrRadiusMm = 1.5;  // shaft radius 0.6 mm
  c.tool.shaftLengthMm = 12.0;
  c.tool.sampleSpacingMm = 1.0;
  c.haptic.stiffnessNPerMm = 4.0;
  c.haptic.forceLimitN = 3.0;
  if (!shaftContact) c.contact.maxPassiveDepthMm = 1e-9;  // every shaft contact released at once
  const core::Tool shape(c.tool);
  const double shaftR = shape.params().shaftRadiusMm;
  const Vec3 from{5.0 + shaftR + startGapMm, 0.0, -8.0};
  const Vec3 to{5.0 + shaftR - pushMm, 0.0, -8.0};
  HandDevice hand(from, to, 1.0, 2.0, axis, turnTo != nullptr ? *turnTo : axis, /*kHand=*/1.0);
  WallRun out;
  core::Tool tool(c.tool);  // the simulator's tool, re-posed from each step for the oracle
  c.onCollisionStep = [&](const CollisionStepInfo& step) {
    tool.resetPose(step.burr.b, step.axis);
    double deepest = -1e300;
    const auto& samples = tool.samples();
    for (std::size_t i = 1; i < samples.size(); ++i)
      deepest = std::max(deepest, oracle.depth(samples[i].position));
    out.maxShaftDepth = std::max(out.maxShaftDepth, deepest);
    out.finalShaftDepth = deepest;
    out.minBurrClearance =
        std::min(out.minBurrClearance, -oracle.depth(samples[0].position) - c.tool.burrRadiusMm);
  };
  Simulator sim(core::HierarchicalMesh(std::move(m), core::ErosionParams{3}), hand, c);
  const double before = sim.mesh().remainingVolumeMm3();
  const SimulationStats s = sim.runDeterministic();
  for (const auto& f : sim.forceLog()) out.maxForce = std::max(out.maxForce, len3(f.force));
  out.removed = s.removedVolumeMm3;
  out.volumeChange = before - sim.mesh().remainingVolumeMm3();
  out.erosionEvents = s.erosionEvents;
  out.finalX = hand.position()[0];
  return out;
}

// The penalty spring holds the shaft with force k * depth, at most the device limit: a shaft
// held at the limit is limit / k deep. The hand here pushes with less than the limit (1 N/mm
// times at most 2.5 mm), so the stated tolerance is that depth plus the 5 ms collision lag.
constexpr double kToleranceMm = 3.0 / 4.0;

TEST(ShaftContact, ShaftDrivenSidewaysIntoAWallStopsAtTheSurface) {
  // Upright, tilted along the wall (y) and tilted away from it (x): the 6-DoF axis.
  for (const Vec3& axis :
       {Vec3{0.0, 0.0, 1.0}, Vec3{0.0, 0.287348, 0.957826}, Vec3{0.25, 0.0, 0.968246}}) {
    const WallRun r = pushShaftIntoWall(axis, true);
    SCOPED_TRACE(::testing::Message() << "axis " << axis[0] << "," << axis[2]);
    std::printf(
        "axis (%.3f, %.3f, %.3f): deepest shaft point %.3f mm (final %.3f), burr clearance "
        "%.2f mm, max force %.2f N, removed %.3g mm3\n",
        axis[0], axis[1], axis[2], r.maxShaftDepth, r.finalShaftDepth, r.minBurrClearance,
        r.maxForce, r.removed);
    EXPECT_GT(r.minBurrClearance, 0.5) << "the burr must not touch the bone in this test";
    EXPECT_GT(r.maxShaftDepth, 0.05) << "the shaft never reached the wall";
    EXPECT_LE(r.maxShaftDepth, kToleranceMm);
    EXPECT_LE(r.finalShaftDepth, kToleranceMm);
    EXPECT_GT(r.finalShaftDepth, 0.0);  // resting against it, pushed back by the wall
    EXPECT_LE(r.maxForce, 3.0 * (1 + 1e-12));
    EXPECT_GT(r.maxForce, 0.5);
    EXPECT_EQ(r.erosionEvents, 0u);
    EXPECT_EQ(r.removed, 0.0);
    EXPECT_EQ(r.volumeChange, 0.0);
  }
}

// The 6-DoF case: the burr stays put and the handpiece turns about it, from 10 deg away from the
// wall to 15 deg into it, which without contact would put the top of the shaft 2.6 mm deep. The
// wall pushes the device's translation back until the shaft rests on it.
TEST(ShaftContact, HandpieceTurnedIntoAWallStopsAtTheSurface) {
  const double away = 10.0 * std::acos(-1.0) / 180.0, into = -15.0 * std::acos(-1.0) / 180.0;
  const Vec3 from{std::sin(away), 0.0, std::cos(away)}, to{std::sin(into), 0.0, std::cos(into)};
  for (bool contact : {true, false}) {
    const WallRun r = pushShaftIntoWall(from, contact, &to, /*startGapMm=*/0.5, /*pushMm=*/-0.5);
    std::printf(
        "turned into the wall (shaft contact %s): deepest shaft point %.3f mm (final "
        "%.3f), max force %.2f N, burr moved to x = %.2f\n",
        contact ? "on" : "off", r.maxShaftDepth, r.finalShaftDepth, r.maxForce, r.finalX);
    EXPECT_GT(r.minBurrClearance, 0.5);
    EXPECT_EQ(r.removed, 0.0);
    if (contact) {
      EXPECT_GT(r.maxShaftDepth, 0.05);
      EXPECT_LE(r.maxShaftDepth, kToleranceMm);
      EXPECT_LE(r.maxForce, 3.0 * (1 + 1e-12));
    } else {
      EXPECT_GT(r.maxShaftDepth, 2.0);  // positive control
    }
  }
}

TEST(ShaftContact, PositiveControlWithoutShaftForcesTheOracleSeesItPassThrough) {
  const WallRun r = pushShaftIntoWall({0.0, 0.0, 1.0}, false);
  std::printf("no shaft contact: deepest shaft point %.3f mm (final %.3f)\n", r.maxShaftDepth,
              r.finalShaftDepth);
  EXPECT_GT(r.minBurrClearance, 0.5);
  EXPECT_GT(r.maxShaftDepth, 2.0);  // the hand's full 2.5 mm, nothing stops it
  EXPECT_GT(r.finalShaftDepth, 2.0);
  EXPECT_GT(r.maxShaftDepth, kToleranceMm);
  EXPECT_EQ(r.removed, 0.0);  // and even passing through, the shaft does not cut
}

}  // namespace
}  // namespace tetdrill::haptics
