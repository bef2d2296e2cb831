// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: classification of a tet against the eroding capsule (paper §3.2: a node is
// inside, outside, or crosses the border of the tool and is refined).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core::hierarchy {

// The capsule with the quantities every distance query needs, computed once per step.
struct CapsuleQuery {
  Vec3 a{};
  Vec3 b{};
  double radius = 0.0;
  Vec3 ab{};
  double invL2 = 0.0;  // 1 / |ab|^2, 0 for a sphere
  double r2 = 0.0;
  explicit CapsuleQuery(const Capsule& c)
      : a(c.a), b(c.b), radius(c.radius), r2(c.radius * c.radius) {
    ab = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    invL2 = l2 > 0 ? 1.0 / l2 : 0.0;
  }
};

// Squared distance from p to the capsule's axis [a, b].
inline double segDist2(const CapsuleQuery& c, const Vec3& p) {
  const Vec3 ap = {p[0] - c.a[0], p[1] - c.a[1], p[2] - c.a[2]};
  const double t = std::clamp(dot(ap, c.ab) * c.invL2, 0.0, 1.0);
  const Vec3 q = {ap[0] - t * c.ab[0], ap[1] - t * c.ab[1], ap[2] - t * c.ab[2]};
  return dot(q, q);
}

inline Vec3 centroid(const std::array<Vec3, 4>& p) {
  return {0.25 * (p[0][0] + p[1][0] + p[2][0] + p[3][0]),
          0.25 * (p[0][1] + p[1][1] + p[2][1] + p[3][1]),
          0.25 * (p[0][2] + p[1][2] + p[2][2] + p[3][2])};
}

enum class Classification { kOutside, kInside, kCrossing };

// The scale of a classification's rounding: 1 + radius + per coordinate the largest |x| of the
// tool's ends and the points `p` (a node's corners also bound its children's points).
inline double classifyScale(const CapsuleQuery& c, const std::array<Vec3, 4>& p) {
  double mag = 1.0 + c.radius;
  for (int j = 0; j < 3; ++j) {
    double m = std::max(std::abs(c.a[j]), std::abs(c.b[j]));
    for (const Vec3& q : p) m = std::max(m, std::abs(q[j]));
    mag += m;
  }
  return mag;
}

// A vertex whose segDist2 is below this lies inside the capsule by more than 1e-6 * mag (mag:
// classifyScale of the tet), a margin far above the rounding of every test classifyNotInside
// runs: that tet is not outside, and each of those tests (bounding sphere, separating planes,
// face planes, the exact distance) answers so, so classifyNotInside returns kCrossing for it.
// The walk and classify() skip the tests then: the same answer, cheaper. -1 (no vertex proves
// it) when the radius is too small for the margin.
inline double crossingDist2(const CapsuleQuery& c, double mag) {
  const double inner = c.radius - 1e-6 * mag;
  return inner > 0.5 * c.radius ? inner * inner : -1.0;
}

// Whether the plane normal to the direction from x's nearest axis point to x (none when x is on
// the axis) separates the tet p from the capsule with a margin of 1e-9 * scale (classifyNotInside's
// plane tests: scale must bound the rounding scale of p, x and the tool's ends).
bool planeSeparates(const CapsuleQuery& c, const std::array<Vec3, 4>& p, const Vec3& x,
                    double scale);
// The vertex of p nearest the capsule's axis (the first of equals).
const Vec3& nearestVertex(const CapsuleQuery& c, const std::array<Vec3, 4>& p);

// §3.2 classification against the capsule. Inside: all 4 vertices inside (the capsule is convex).
// Outside: proven by a bounding sphere or a separating plane (conservative: never wrong,
// possibly "crossing" for a tet that just misses the tool).
Classification classify(const CapsuleQuery& c, const std::array<Vec3, 4>& p);

// Outside or crossing, for a tet known to have a vertex outside the capsule.
// precise: also try separating planes, then the exact distance. Worth it for a leaf (a wrong
// "crossing" would refine it for nothing); for an internal node a wrong "crossing" only costs a
// visit of its children.
Classification classifyNotInside(const CapsuleQuery& c, const std::array<Vec3, 4>& p,
                                 bool precise = true);

// At the limit depth only "inside" matters (else the centroid decides): kCrossing stands for
// "not inside".
Classification classifyAtLimit(const CapsuleQuery& c, const std::array<Vec3, 4>& p);

}  // namespace tetdrill::core::hierarchy
