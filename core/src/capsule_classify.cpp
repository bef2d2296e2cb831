// SPDX-License-Identifier: AGPL-3.0-or-later
// §3.2: classification of a tet against the capsule (capsule_classify.h), with the exact
// point/segment/triangle distances it falls back on.
#include "capsule_classify.h"

#include <cmath>
#include <limits>

#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill::core::hierarchy {

namespace {

// Squared distance from p to the segment [a, b].
double pointSegDist2(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub(b, a);
  const Vec3 ap = sub(p, a);
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(dot(ap, ab) / l2, 0.0, 1.0) : 0.0;
  const Vec3 q = {ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]};
  return dot(q, q);
}

// Squared distance from p to the triangle (a, b, c): the plane distance when p projects inside,
// else the nearest edge.
double pointTriDist2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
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
  return std::min({pointSegDist2(p, a, b), pointSegDist2(p, b, c), pointSegDist2(p, c, a)});
}

// Squared distance between the segments [p0, p1] and [q0, q1]: the minimum of a convex function
// over [0,1]^2 is either the unconstrained minimum (when inside) or on the square's boundary,
// where one segment is reduced to an endpoint.
double segSegDist2(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  double best = std::min({pointSegDist2(p0, q0, q1), pointSegDist2(p1, q0, q1),
                          pointSegDist2(q0, p0, p1), pointSegDist2(q1, p0, p1)});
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

// Exact test "distance(capsule axis, tet) > radius": the axis misses the tet (clipped against
// the 4 face planes) and every feature pair is farther than the radius.
bool exactlyOutside(const CapsuleQuery& c, const std::array<Vec3, 4>& p) {
  double t0 = 0.0, t1 = 1.0;
  bool misses = false;
  for (int f = 0; f < 4 && !misses; ++f) {
    const Vec3& q0 = p[scheme::faceSlotToVertex(f, 0)];
    Vec3 n = cross(sub(p[scheme::faceSlotToVertex(f, 1)], q0),
                   sub(p[scheme::faceSlotToVertex(f, 2)], q0));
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
    const Vec3& x = p[scheme::faceSlotToVertex(f, 0)];
    const Vec3& y = p[scheme::faceSlotToVertex(f, 1)];
    const Vec3& z = p[scheme::faceSlotToVertex(f, 2)];
    d2 = std::min({d2, pointTriDist2(c.a, x, y, z), pointTriDist2(c.b, x, y, z)});
    if (d2 <= c.r2) return false;  // the minimum can only go down: the answer is known
  }
  for (int e = 0; e < 6 && d2 > c.r2; ++e) {
    static constexpr int kE[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    d2 = std::min(d2, segSegDist2(c.a, c.b, p[kE[e][0]], p[kE[e][1]]));
  }
  return d2 > c.r2;
}

}  // namespace

bool planeSeparates(const CapsuleQuery& c, const std::array<Vec3, 4>& p, const Vec3& x,
                    double scale) {
  const Vec3 ax = sub(x, c.a);
  const double t = std::clamp(dot(ax, c.ab) * c.invL2, 0.0, 1.0);
  const Vec3 u = {ax[0] - t * c.ab[0], ax[1] - t * c.ab[1], ax[2] - t * c.ab[2]};
  const double ul = std::sqrt(dot(u, u));
  if (!(ul > 0)) return false;
  double minV = std::numeric_limits<double>::infinity();
  for (const Vec3& q : p) minV = std::min(minV, dot(sub(q, c.a), u));
  const double maxS = std::max(0.0, dot(c.ab, u));
  return (minV - maxS) / ul > c.radius + 1e-9 * scale;
}

const Vec3& nearestVertex(const CapsuleQuery& c, const std::array<Vec3, 4>& p) {
  int best = 0;
  double d2 = segDist2(c, p[0]);
  for (int k = 1; k < 4; ++k) {
    const double dk = segDist2(c, p[k]);
    if (dk < d2) {
      d2 = dk;
      best = k;
    }
  }
  return p[best];
}

Classification classifyNotInside(const CapsuleQuery& c, const std::array<Vec3, 4>& p,
                                 bool precise) {
  const Vec3 g = {0.25 * (p[0][0] + p[1][0] + p[2][0] + p[3][0]),
                  0.25 * (p[0][1] + p[1][1] + p[2][1] + p[3][1]),
                  0.25 * (p[0][2] + p[1][2] + p[2][2] + p[3][2])};
  double rr = 0.0;
  for (const Vec3& q : p) rr = std::max(rr, dot(sub(q, g), sub(q, g)));
  const double reach = c.radius + std::sqrt(rr);
  if (segDist2(c, g) > reach * reach) return Classification::kOutside;
  if (!precise) return Classification::kCrossing;
  // Separating plane normal to the direction from the nearest axis point to the centroid: 4 dot
  // products, and it settles most leaves just outside the tool. It answers only with a margin far
  // above rounding (1e-9 relative), where the exact test below is certain to say "outside" too, so
  // the classification is unchanged (bit-identical results), only cheaper.
  {
    const double scale = 1.0 + c.radius + std::abs(c.a[0]) + std::abs(c.a[1]) + std::abs(c.a[2]) +
                         std::abs(g[0]) + std::abs(g[1]) + std::abs(g[2]);
    if (planeSeparates(c, p, g, scale)) return Classification::kOutside;
  }
  // The same plane test normal to the direction from the axis to the nearest vertex: near the
  // capsule's surface the nearest vertex points to the tet's nearest feature better than the
  // centroid does, and it settles most of the leaves that would reach the exact test (on the
  // box 85 % of them). Its margin is 1e-9 times classifyScale, which bounds every |x| the test
  // reads (the tet's points, the tool's ends): again far above its rounding, so the exact test
  // would say "outside" too.
  if (planeSeparates(c, p, nearestVertex(c, p), classifyScale(c, p))) {
    return Classification::kOutside;
  }
  for (int f = 0; f < 4; ++f) {
    const Vec3& o = p[f];
    const Vec3& q0 = p[scheme::faceSlotToVertex(f, 0)];
    Vec3 n = cross(sub(p[scheme::faceSlotToVertex(f, 1)], q0),
                   sub(p[scheme::faceSlotToVertex(f, 2)], q0));
    if (dot(n, sub(o, q0)) > 0) n = {-n[0], -n[1], -n[2]};
    const double len = std::sqrt(dot(n, n));
    if (!(len > 0)) continue;
    const double da = dot(n, sub(c.a, q0)) / len;
    const double db = dot(n, sub(c.b, q0)) / len;
    if (std::min(da, db) > c.radius) return Classification::kOutside;
  }
  return exactlyOutside(c, p) ? Classification::kOutside : Classification::kCrossing;
}

Classification classify(const CapsuleQuery& c, const std::array<Vec3, 4>& p) {
  std::array<double, 4> d2;
  bool all = true;
  for (int k = 0; k < 4; ++k) {
    d2[k] = segDist2(c, p[k]);
    all = all && d2[k] <= c.r2;
  }
  if (all) return Classification::kInside;
  // A vertex well inside: crossing, as classifyNotInside would find (crossingDist2).
  const double deep2 = crossingDist2(c, classifyScale(c, p));
  for (const double d : d2) {
    if (d < deep2) return Classification::kCrossing;
  }
  return classifyNotInside(c, p);
}

// At the limit depth only "inside" matters (else the centroid decides): kCrossing stands for
// "not inside".
Classification classifyAtLimit(const CapsuleQuery& c, const std::array<Vec3, 4>& p) {
  const double r2 = c.r2;
  for (const Vec3& q : p) {
    if (segDist2(c, q) > r2) return Classification::kCrossing;
  }
  return Classification::kInside;
}

}  // namespace tetdrill::core::hierarchy
