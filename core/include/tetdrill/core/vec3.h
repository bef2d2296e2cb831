// SPDX-License-Identifier: AGPL-3.0-or-later
// Small inline arithmetic on core::Vec3 (a point or vector in mm, see tet_mesh.h): the one copy of
// the sub/add/dot/cross helpers that the modules used to write again in each file. Each function
// evaluates exactly the expression its callers used to write by hand, in the same order, so moving
// a caller onto these helpers does not change a single floating-point result.
#pragma once
#include <cmath>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

/// a + b.
[[nodiscard]] inline Vec3 add(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}

/// a - b.
[[nodiscard]] inline Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

/// a * s.
[[nodiscard]] inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }

/// Dot product a . b.
[[nodiscard]] inline double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// Cross product a x b (right-handed).
[[nodiscard]] inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

/// Squared length |a|^2.
[[nodiscard]] inline double norm2(const Vec3& a) { return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]; }

/// Length |a|.
[[nodiscard]] inline double norm(const Vec3& a) { return std::sqrt(norm2(a)); }

/// Squared distance |a - b|^2.
[[nodiscard]] inline double dist2(const Vec3& a, const Vec3& b) { return norm2(sub(a, b)); }

/// Distance |a - b|.
[[nodiscard]] inline double dist(const Vec3& a, const Vec3& b) { return std::sqrt(dist2(a, b)); }

/// Midpoint 0.5 * (a + b) (the edge midpoint of the paper's 1:8 subdivision, §2).
[[nodiscard]] inline Vec3 mid(const Vec3& a, const Vec3& b) {
  return {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
}

/// a + t * (b - a).
[[nodiscard]] inline Vec3 lerp(const Vec3& a, const Vec3& b, double t) {
  return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
}

}  // namespace tetdrill::core
