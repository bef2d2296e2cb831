// SPDX-License-Identifier: AGPL-3.0-or-later
// The "vertex well inside" shortcut of the classification (core/src/capsule_classify.h,
// crossingDist2; issue 10): the frontier walk and classify() answer kCrossing, without running
// classifyNotInside, for a tet with a vertex inside the capsule by more than the margin. Here the
// shortcut is compared with the slow classification on random tets whose vertices lie within
// 1e-12 .. 1e-2 (relative) of the capsule's surface, inside and outside, small and large, near
// and far from the origin: wherever the shortcut fires, classifyNotInside (precise or not) says
// kCrossing, and classify() equals the plain "all inside, else classifyNotInside". A negative
// control moves the margin 1e-6 outside the surface: the same comparison then finds tets that
// the slow classification proves outside.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "capsule_classify.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;
using core::Vec3;

// classify() as it was before the shortcut: the reference.
hc::Classification slowClassify(const hc::CapsuleQuery& c, const std::array<Vec3, 4>& p) {
  bool all = true;
  for (const Vec3& q : p) all = all && hc::segDist2(c, q) <= c.r2;
  return all ? hc::Classification::kInside : hc::classifyNotInside(c, p);
}

struct Case {
  hc::CapsuleQuery tool;
  std::array<Vec3, 4> p;
};

// A capsule and a tet with vertex 0 at (1 + rel) * radius from the axis (rel may be negative),
// the others within `size` of it.
Case randomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> e(-12.0, -2.0);
  const double far = std::pow(10.0, 2.0 * (u(rng) + 1.0));  // 1 .. 1e4 mm from the origin
  const Vec3 a = {far * u(rng), far * u(rng), far * u(rng)};
  const double len = rng() % 4 == 0 ? 0.0 : std::pow(10.0, 1.5 * u(rng));  // some spheres
  Vec3 dir = {u(rng), u(rng), u(rng)};
  const double dl = std::sqrt(core::dot(dir, dir)) + 1e-300;
  dir = {dir[0] / dl, dir[1] / dl, dir[2] / dl};
  const Vec3 b = {a[0] + len * dir[0], a[1] + len * dir[1], a[2] + len * dir[2]};
  const double radius = std::pow(10.0, 1.5 * u(rng) - 0.5);  // 0.01 .. 10 mm
  hc::CapsuleQuery tool(core::Capsule{a, b, radius});
  // Vertex 0: from a point of the axis, out along a random direction normal-ish to it.
  const double t = 0.5 * (u(rng) + 1.0);
  const Vec3 x = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
  Vec3 n = {u(rng), u(rng), u(rng)};
  if (len > 0) {
    const double s = core::dot(n, dir);
    n = {n[0] - s * dir[0], n[1] - s * dir[1], n[2] - s * dir[2]};
  }
  const double nl = std::sqrt(core::dot(n, n)) + 1e-300;
  const double rel = (rng() % 2 ? 1.0 : -1.0) * std::pow(10.0, e(rng));
  const double d = (1.0 + rel) * radius / nl;
  Case k{tool, {}};
  k.p[0] = {x[0] + d * n[0], x[1] + d * n[1], x[2] + d * n[2]};
  const double size = radius * std::pow(10.0, 2.0 * u(rng) - 1.0);
  for (int v = 1; v < 4; ++v) {
    // Mostly outward (tets just outside the capsule, the ones the slow tests settle).
    const double out = rng() % 2 ? 0.5 * (u(rng) + 1.0) : u(rng);
    for (int j = 0; j < 3; ++j) k.p[v][j] = k.p[0][j] + size * (out * n[j] / nl + 0.5 * u(rng));
  }
  return k;
}

// Whether a vertex of the tet is below `deep2` (the shortcut, or a broken one).
bool fires(const Case& k, double deep2) {
  return std::any_of(k.p.begin(), k.p.end(),
                     [&](const Vec3& q) { return hc::segDist2(k.tool, q) < deep2; });
}

TEST(ClassifyShortcut, AVertexWellInsideIsWhatTheSlowClassificationSays) {
  std::mt19937_64 rng(2006);
  int fired = 0, slowOutside = 0;
  for (int i = 0; i < 200000; ++i) {
    const Case k = randomCase(rng);
    const double deep2 = hc::crossingDist2(k.tool, hc::classifyScale(k.tool, k.p));
    ASSERT_EQ(hc::classify(k.tool, k.p), slowClassify(k.tool, k.p)) << "case " << i;
    const hc::Classification precise = hc::classifyNotInside(k.tool, k.p, true);
    if (precise == hc::Classification::kOutside) ++slowOutside;
    if (!fires(k, deep2)) continue;
    ++fired;
    ASSERT_EQ(precise, hc::Classification::kCrossing) << "case " << i;
    ASSERT_EQ(hc::classifyNotInside(k.tool, k.p, false), hc::Classification::kCrossing)
        << "case " << i;
  }
  // Both kinds are well represented (the comparison means something).
  EXPECT_GT(fired, 50000);
  EXPECT_GT(slowOutside, 20000);
}

// Negative control: a margin 1e-6 outside the surface instead of inside claims "crossing" for
// tets that the slow classification proves outside.
TEST(ClassifyShortcut, AMarginOutsideTheSurfaceIsCaught) {
  std::mt19937_64 rng(2006);
  int wrong = 0;
  for (int i = 0; i < 200000; ++i) {
    const Case k = randomCase(rng);
    const double broken = k.tool.radius + 1e-6 * hc::classifyScale(k.tool, k.p);
    if (fires(k, broken * broken) &&
        hc::classifyNotInside(k.tool, k.p, true) == hc::Classification::kOutside) {
      ++wrong;
    }
  }
  EXPECT_GT(wrong, 100);
}

}  // namespace
}  // namespace tetdrill
