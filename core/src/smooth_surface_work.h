// SPDX-License-Identifier: AGPL-3.0-or-later
// Private to smooth_surface_cleanup.cpp and smooth_surface_separation.cpp: the surface being
// cleaned up (positions, exact positions, constraints, triangles) and the pieces both use.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "smooth_surface_internal.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core::smooth_detail {

struct Work {
  const SmoothProjector& proj;
  std::vector<Vec3> pos;
  std::vector<Vec3> ref;  // exact positions (new points: the exact midpoint they split)
  std::vector<SurfaceConstraint> con;
  std::vector<std::uint8_t> moved;  // on the swept boundary, free to slide on it
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint32_t> rootId;
  std::vector<Vec3> exactNormal;  // per triangle: the exact (parent) face's unit normal
  std::vector<std::uint8_t> cut;  // per triangle: not on the original surface
};

/// Triangle t's normal (not normalised); its area in *area.
Vec3 triNormal(const Work& w, std::size_t t, double* area = nullptr);
/// Whether triangle t points against the surface it should follow (see the definition).
bool folded(const Work& w, std::size_t t);

struct Separation {
  std::size_t offendingBefore = 0;  // pairs and folded triangles
  std::size_t offendingAfter = 0;
  std::size_t relaxed = 0;  // vertices moved back towards their exact position
};

/// Splits each edge where two material sub-tets touch (four triangles) with one midpoint per
/// material wedge; returns the midpoints of each edge as a group (separateMidpoints), and each
/// new triangle's parent.
std::vector<std::vector<std::uint32_t>> splitPinchedEdges(
    std::vector<Vec3>& ref, std::vector<Vec3>& pos, std::vector<std::array<std::uint32_t, 3>>& tris,
    std::vector<std::uint32_t>& rootId, std::vector<std::uint32_t>& parent);
/// Moves each group's midpoints `eps` into their own wedges.
void separateMidpoints(Work& w, const std::vector<std::vector<std::uint32_t>>& groups, double eps);

/// Moves the vertices of touching or crossing triangle pairs (and of original-surface triangles
/// inverted within their face) back towards their exact positions until none is left, at most
/// `rounds` rounds; `delta` is the touching distance (smooth_surface_separation.cpp).
Separation separateSheets(Work& w, double delta, int rounds);

}  // namespace tetdrill::core::smooth_detail
