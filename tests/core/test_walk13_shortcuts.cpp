// SPDX-License-Identifier: AGPL-3.0-or-later
// Two shortcuts of the frontier walk (issue 10, session 13), each against the slow path it
// replaces, on random tets near the capsule's surface:
//  - classifyNotInside's second plane test (normal to the direction from the axis to the
//    nearest vertex, core/src/capsule_classify.cpp): the classification must be the one of the
//    function without it (copied below with the exact test it falls back on), precise or not;
//    the sample must hold tets the new test settles that would have reached the exact test;
//  - childCentroidsOutside's early "no" when the node's centroid is inside the capsule
//    (core/src/erosion_children.h): the answer and its g and u must be those of the test
//    without it; the sample must hold centroids inside, "yes" answers and "no" answers with the
//    centroid outside.
// Each has a negative control: a broken shortcut (a negative margin; an early "no" at 1.2 times
// the radius) that the same comparison catches.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "capsule_classify.h"
#include "erosion_children.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;
namespace fr = core::hierarchy::frontier;
namespace sc = core::scheme;
using core::cross;
using core::dot;
using core::sub;
using core::Vec3;

// ---- classifyNotInside as it was before the nearest-vertex plane (main 89f296e)
// ------------------
double refPointSegDist2(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub(b, a);
  const Vec3 ap = sub(p, a);
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(dot(ap, ab) / l2, 0.0, 1.0) : 0.0;
  const Vec3 q = {ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]};
  return dot(q, q);
}

double refPointTriDist2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross(sub(b, a), sub(c, a));
  const double n2 = dot(n, n);
  if (n2 > 0) {
    const double h = dot(n, sub(p, a));
    const Vec3 q = {p[0] - h / n2 * n[0], p[1] - h / n2 * n[1], p[2] - h / n2 * n[2]};
    if (dot(n, cross(sub(b, a), sub(q, a))) >= 0 && dot(n, cross(sub(c, b), sub(q, b))) >= 0 &&
        dot(n, cross(sub(a, c), sub(q, c))) >= 0) {
      return h * h / n2;
    }
  }
  return std::min(
      {refPointSegDist2(p, a, b), refPointSegDist2(p, b, c), refPointSegDist2(p, c, a)});
}

double refSegSegDist2(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  double best = std::min({refPointSegDist2(p0, q0, q1), refPointSegDist2(p1, q0, q1),
                          refPointSegDist2(q0, p0, p1), refPointSegDist2(q1, p0, p1)});
  const Vec3 d1 = sub(p1, p0);
  const Vec3 d2 = sub(q1, q0);
  const Vec3 r = sub(p0, q0);
  const double a = dot(d1, d1), b = dot(d1, d2), e = dot(d2, d2);
  const double cc = dot(d1, r), f = dot(d2, r);
  const double den = a * e - b * b;
  if (den > 1e-300 * a * e) {
    const double sP = (b * f - cc * e) / den;
    const double tQ = (a * f - b * cc) / den;
    if (sP > 0 && sP < 1 && tQ > 0 && tQ < 1) {
      const Vec3 x = {p0[0] + sP * d1[0] - q0[0] - tQ * d2[0],
                      p0[1] + sP * d1[1] - q0[1] - tQ * d2[1],
                      p0[2] + sP * d1[2] - q0[2] - tQ * d2[2]};
      best = std::min(best, dot(x, x));
    }
  }
  return best;
}

bool refExactlyOutside(const hc::CapsuleQuery& c, const std::array<Vec3, 4>& p) {
  double t0 = 0.0, t1 = 1.0;
  bool misses = false;
  for (int f = 0; f < 4 && !misses; ++f) {
    const Vec3& q0 = p[sc::faceSlotToVertex(f, 0)];
    Vec3 n = cross(sub(p[sc::faceSlotToVertex(f, 1)], q0), sub(p[sc::faceSlotToVertex(f, 2)], q0));
    if (dot(n, sub(p[f], q0)) > 0) n = {-n[0], -n[1], -n[2]};
    const double num = dot(n, sub(c.a, q0));
    const double den = dot(n, c.ab);
    if (den == 0.0) {
      misses = num > 0;
    } else if (den > 0) {
      t1 = std::min(t1, -num / den);
    } else {
      t0 = std::max(t0, -num / den);
    }
    misses = misses || t0 > t1;
  }
  if (!misses) return false;
  double d2 = std::numeric_limits<double>::infinity();
  for (int f = 0; f < 4; ++f) {
    const Vec3& x = p[sc::faceSlotToVertex(f, 0)];
    const Vec3& y = p[sc::faceSlotToVertex(f, 1)];
    const Vec3& z = p[sc::faceSlotToVertex(f, 2)];
    d2 = std::min({d2, refPointTriDist2(c.a, x, y, z), refPointTriDist2(c.b, x, y, z)});
    if (d2 <= c.r2) return false;
  }
  for (int e = 0; e < 6 && d2 > c.r2; ++e) {
    static constexpr int kE[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    d2 = std::min(d2, refSegSegDist2(c.a, c.b, p[kE[e][0]], p[kE[e][1]]));
  }
  return d2 > c.r2;
}

// Which test settled a tet (the reference's): 0 crossing, 1 sphere, 2 centroid plane, 3 face
// planes, 4 the exact test.
int refClassify(const hc::CapsuleQuery& c, const std::array<Vec3, 4>& p, bool precise) {
  const Vec3 g = core::hierarchy::centroid(p);
  double rr = 0.0;
  for (const Vec3& q : p) rr = std::max(rr, dot(sub(q, g), sub(q, g)));
  const double reach = c.radius + std::sqrt(rr);
  if (hc::segDist2(c, g) > reach * reach) return 1;
  if (!precise) return 0;
  {
    const Vec3 ag = sub(g, c.a);
    const double t = std::clamp(dot(ag, c.ab) * c.invL2, 0.0, 1.0);
    const Vec3 u = {ag[0] - t * c.ab[0], ag[1] - t * c.ab[1], ag[2] - t * c.ab[2]};
    const double ul = std::sqrt(dot(u, u));
    if (ul > 0) {
      double minV = std::numeric_limits<double>::infinity();
      for (const Vec3& q : p) minV = std::min(minV, dot(sub(q, c.a), u));
      const double maxS = std::max(0.0, dot(c.ab, u));
      const double scale = 1.0 + c.radius + std::abs(c.a[0]) + std::abs(c.a[1]) + std::abs(c.a[2]) +
                           std::abs(g[0]) + std::abs(g[1]) + std::abs(g[2]);
      if ((minV - maxS) / ul > c.radius + 1e-9 * scale) return 2;
    }
  }
  for (int f = 0; f < 4; ++f) {
    const Vec3& o = p[f];
    const Vec3& q0 = p[sc::faceSlotToVertex(f, 0)];
    Vec3 n = cross(sub(p[sc::faceSlotToVertex(f, 1)], q0), sub(p[sc::faceSlotToVertex(f, 2)], q0));
    if (dot(n, sub(o, q0)) > 0) n = {-n[0], -n[1], -n[2]};
    const double len = std::sqrt(dot(n, n));
    if (!(len > 0)) continue;
    const double da = dot(n, sub(c.a, q0)) / len;
    const double db = dot(n, sub(c.b, q0)) / len;
    if (std::min(da, db) > c.radius) return 3;
  }
  return refExactlyOutside(c, p) ? 4 : 0;
}

struct Case {
  hc::CapsuleQuery tool;
  std::array<Vec3, 4> p;
};

// A capsule and a tet with vertex 0 at (1 + rel) * radius from the axis (|rel| 1e-12 .. 0.3,
// mostly outside), the others within `size` of it, mostly outward: the tets just outside the
// capsule that the slow tests settle.
Case randomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> e(-12.0, -0.5);
  const double far = std::pow(10.0, 1.5 * (u(rng) + 1.0));  // 1 .. 1e3 mm from the origin
  const Vec3 a = {far * u(rng), far * u(rng), far * u(rng)};
  const double len = rng() % 4 == 0 ? 0.0 : std::pow(10.0, 1.5 * u(rng) - 1.0);
  Vec3 dir = {u(rng), u(rng), u(rng)};
  const double dl = std::sqrt(dot(dir, dir)) + 1e-300;
  dir = {dir[0] / dl, dir[1] / dl, dir[2] / dl};
  const Vec3 b = {a[0] + len * dir[0], a[1] + len * dir[1], a[2] + len * dir[2]};
  const double radius = std::pow(10.0, u(rng));  // 0.1 .. 10 mm
  hc::CapsuleQuery tool(core::Capsule{a, b, radius});
  const double t = 0.5 * (u(rng) + 1.0);
  const Vec3 x = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
  Vec3 n = {u(rng), u(rng), u(rng)};
  if (len > 0) {
    const double s = dot(n, dir);
    n = {n[0] - s * dir[0], n[1] - s * dir[1], n[2] - s * dir[2]};
  }
  const double nl = std::sqrt(dot(n, n)) + 1e-300;
  const double rel = (rng() % 4 ? 1.0 : -1.0) * std::pow(10.0, e(rng));
  const double d = (1.0 + rel) * radius / nl;
  Case k{tool, {}};
  k.p[0] = {x[0] + d * n[0], x[1] + d * n[1], x[2] + d * n[2]};
  const double size = radius * std::pow(10.0, 1.5 * u(rng) - 1.5);
  for (int v = 1; v < 4; ++v) {
    const double out = rng() % 2 ? 0.5 * (u(rng) + 1.0) : u(rng);
    for (int j = 0; j < 3; ++j) k.p[v][j] = k.p[0][j] + size * (out * n[j] / nl + 0.5 * u(rng));
  }
  return k;
}

bool outsideOf(int ref) { return ref != 0; }

TEST(Walk13Shortcuts, NearestVertexPlaneKeepsTheClassification) {
  std::mt19937_64 rng(20261224);
  int reachedExact = 0, settledByNew = 0, exactCrossing = 0;
  for (int i = 0; i < 300000; ++i) {
    const Case k = randomCase(rng);
    for (const bool precise : {true, false}) {
      const int ref = refClassify(k.tool, k.p, precise);
      const hc::Classification got = hc::classifyNotInside(k.tool, k.p, precise);
      ASSERT_EQ(got == hc::Classification::kOutside, outsideOf(ref))
          << "case " << i << " precise " << precise << " ref " << ref;
      if (!precise) continue;
      const bool fired = hc::planeSeparates(k.tool, k.p, hc::nearestVertex(k.tool, k.p),
                                            hc::classifyScale(k.tool, k.p));
      if (ref == 4 || ref == 0) ++reachedExact;
      if (ref == 0) ++exactCrossing;
      if (fired && (ref == 4 || ref == 3)) ++settledByNew;
      // The new test never says "outside" for a tet the exact test calls crossing.
      ASSERT_FALSE(fired && ref == 0) << "case " << i;
    }
  }
  EXPECT_GT(reachedExact, 10000);
  EXPECT_GT(settledByNew, 5000);  // the new test settles tets that reached the exact test
  EXPECT_GT(exactCrossing, 5000);
}

// nearestVertex: the first vertex of least segDist2.
TEST(Walk13Shortcuts, NearestVertexIsTheFirstNearest) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    Case k = randomCase(rng);
    if (i % 3 == 0) k.p[2] = k.p[1];  // ties
    int best = 0;
    for (int v = 1; v < 4; ++v) {
      if (hc::segDist2(k.tool, k.p[v]) < hc::segDist2(k.tool, k.p[best])) best = v;
    }
    ASSERT_EQ(&hc::nearestVertex(k.tool, k.p), &k.p[best]) << "case " << i;
  }
}

// Negative control: the nearest-vertex plane with a margin of -1e-3 times the scale (a plane
// that cuts into the capsule) claims "outside" for tets that the exact test calls crossing.
TEST(Walk13Shortcuts, ANegativeMarginIsCaught) {
  std::mt19937_64 rng(20261224);
  int wrong = 0;
  for (int i = 0; i < 100000; ++i) {
    const Case k = randomCase(rng);
    const double scale = hc::classifyScale(k.tool, k.p);
    // planeSeparates' margin is 1e-9 * scale: a scale of -1e6 * scale gives -1e-3 * scale.
    if (hc::planeSeparates(k.tool, k.p, hc::nearestVertex(k.tool, k.p), -1e6 * scale) &&
        refClassify(k.tool, k.p, true) == 0) {
      ++wrong;
    }
  }
  EXPECT_GT(wrong, 100);
}

// ---- childCentroidsOutside against the test without the early "no"
// -------------------------------
bool refCentroidsOutside(const hc::CapsuleQuery& tool, double mag, const std::array<Vec3, 4>& p,
                         Vec3& g, Vec3& u, double earlyNo2) {
  g = core::hierarchy::centroid(p);
  const Vec3 ag = sub(g, tool.a);
  const double t = std::clamp(dot(ag, tool.ab) * tool.invL2, 0.0, 1.0);
  u = {ag[0] - t * tool.ab[0], ag[1] - t * tool.ab[1], ag[2] - t * tool.ab[2]};
  const double ul = std::sqrt(dot(u, u));
  if (dot(u, u) <= earlyNo2) return false;  // a broken early "no" (negative control)
  if (!(ul > 0)) return false;
  double minV = std::numeric_limits<double>::infinity();
  for (const Vec3& q : p) minV = std::min(minV, dot(sub(core::mid(g, q), tool.a), u));
  const double maxS = std::max(0.0, dot(tool.ab, u));
  return (minV - maxS) / ul > tool.radius + 1e-9 * mag;
}

// A node whose centroid lies at (1 + rel) * radius from the axis, |rel| up to 1.
Case centroidCase(std::mt19937_64& rng, double& mag) {
  Case k = randomCase(rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 g = core::hierarchy::centroid(k.p);
  // Move the node so that its centroid is at a random distance around the radius.
  const double rel = u(rng) * std::pow(10.0, 3.0 * u(rng) - 3.0);
  const Vec3 off = sub(g, k.tool.a);
  const double t = std::clamp(dot(off, k.tool.ab) * k.tool.invL2, 0.0, 1.0);
  const Vec3 axisPt = {k.tool.a[0] + t * k.tool.ab[0], k.tool.a[1] + t * k.tool.ab[1],
                       k.tool.a[2] + t * k.tool.ab[2]};
  Vec3 dirv = sub(g, axisPt);
  const double dl = std::sqrt(dot(dirv, dirv));
  if (dl > 0) {
    const double target = (1.0 + rel) * k.tool.radius;
    const Vec3 shift = core::scale(dirv, target / dl - 1.0);
    for (Vec3& q : k.p) q = core::add(q, shift);
  }
  mag = hc::classifyScale(k.tool, k.p);
  return k;
}

int compareCentroids(double earlyNo) {
  std::mt19937_64 rng(1624);
  int mismatches = 0, inside = 0, yes = 0, noOutside = 0;
  for (int i = 0; i < 300000; ++i) {
    double mag = 0.0;
    const Case k = centroidCase(rng, mag);
    Vec3 g{}, u{}, rg{}, ru{};
    const bool got = fr::childCentroidsOutside(k.tool, mag, k.p, g, u);
    const bool ref = refCentroidsOutside(k.tool, mag, k.p, rg, ru, earlyNo * k.tool.r2);
    if (got != ref || g != rg || u != ru) ++mismatches;
    const bool in = hc::segDist2(k.tool, g) <= k.tool.r2;
    inside += in;
    yes += got;
    noOutside += !got && !in;
  }
  if (earlyNo <= 0.0) {
    EXPECT_GT(inside, 50000);
    EXPECT_GT(yes, 20000);
    EXPECT_GT(noOutside, 20000);
  }
  return mismatches;
}

TEST(Walk13Shortcuts, CentroidInsideAnswersNoLikeTheFullTest) {
  EXPECT_EQ(compareCentroids(0.0), 0);
}

// Negative control: an early "no" up to 1.2 times the radius (1.44 r^2) is caught.
TEST(Walk13Shortcuts, AnEarlyNoOutsideTheRadiusIsCaught) { EXPECT_GT(compareCentroids(1.44), 100); }

}  // namespace
}  // namespace tetdrill
