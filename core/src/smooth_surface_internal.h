// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to the smooth cut surface (smooth_surface.h): helpers shared by the swept-boundary
// projection (smooth_surface_projection.cpp) and the mesh clean-up (smooth_surface_cleanup.cpp).
#pragma once
#include <array>
#include <cmath>

#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core::smooth_detail {

inline Vec3 normalized(const Vec3& v) {
  const double n = norm(v);
  return n > 0 ? scale(v, 1.0 / n) : Vec3{0.0, 0.0, 0.0};
}

// Any unit vector perpendicular to n.
inline Vec3 perpendicular(const Vec3& n) {
  const Vec3 axis = std::abs(n[0]) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized(cross(n, axis));
}

// The directions a vertex under constraint c may move in; returns how many.
inline int freeBasis(const SurfaceConstraint& c, std::array<Vec3, 3>& basis) {
  if (c.planes == 0) {
    basis = {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
    return 3;
  }
  if (c.planes == 1) {
    basis[0] = perpendicular(c.normal[0]);
    basis[1] = cross(c.normal[0], basis[0]);
    return 2;
  }
  if (c.planes == 2) {
    basis[0] = normalized(cross(c.normal[0], c.normal[1]));
    return norm2(basis[0]) > 0.5 ? 1 : 0;
  }
  return 0;
}

}  // namespace tetdrill::core::smooth_detail
