// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: a node's 8 children as the frontier walk (erosion_walk.h) sees them: their
// corners among the node's 10 points (4 corners, 6 edge midpoints), the children the sweep skip
// leaves out, and the distances of their centroids to the tool's axis.
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "capsule_classify.h"
#include "erosion_sweep.h"
#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill::core::hierarchy::frontier {

// Edges of a tet in the order of the midpoints 4..9 of a node's 10 points, and each child
// vertex's point among them.
constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
constexpr int pointOf(scheme::VertexPair v) {
  if (v.a == v.b) return v.a;
  for (int e = 0; e < 6; ++e) {
    if (kEdges[e][0] == v.a && kEdges[e][1] == v.b) return 4 + e;
  }
  return -1;
}
constexpr std::array<std::array<int, 4>, 8> makeChildPoints() {
  std::array<std::array<int, 4>, 8> t{};
  for (int c = 0; c < 8; ++c) {
    for (int k = 0; k < 4; ++k) t[c][k] = pointOf(scheme::kChildVertices[c][k]);
  }
  return t;
}
constexpr std::array<std::array<int, 4>, 8> kChildPoint = makeChildPoints();
// The same as bit masks over the 10 points.
constexpr std::array<std::uint32_t, 8> makeChildMasks() {
  std::array<std::uint32_t, 8> m{};
  for (int c = 0; c < 8; ++c) {
    for (int k = 0; k < 4; ++k) m[c] |= 1u << kChildPoint[c][k];
  }
  return m;
}
constexpr std::array<std::uint32_t, 8> kChildMask = makeChildMasks();

// The set bits of an 8-bit mask (std::popcount is a libgcc call without -mpopcnt).
constexpr std::uint64_t bitCount8(std::uint32_t x) {
  x = x - ((x >> 1) & 0x55u);
  x = (x & 0x33u) + ((x >> 2) & 0x33u);
  return (x + (x >> 4)) & 0x0Fu;
}
static_assert(bitCount8(0xFFu) == 8 && bitCount8(0xA5u) == 4 && bitCount8(0u) == 0);

// The clearance of skipMask for a step's skip half-space, over a mesh whose coordinates are at
// most coordBound in magnitude (and so are every node's points: a rounded midpoint is never
// farther from 0 than its ends). A height (x - c) . n is computed within a few ulps of
// sum_j (|x_j| + |c_j|) |n_j| and a midpoint's position within an ulp of its coordinates: the
// clearance is 1e-9 times that scale, far above both.
inline double skipClearance(const SweepSkip& skip, double coordBound) {
  double s = 0.0;
  for (int j = 0; j < 3; ++j) s += (coordBound + std::abs(skip.c[j])) * std::abs(skip.n[j]);
  return 1e-9 * (1.0 + s);
}

// The children's skip mask (erosion_sweep.h) of a node with points pts (corners first): bit c
// set when child c's 4 points are in the skip half-space (kHalfSpace; else none). When the 4
// corners all lie above the half-space's boundary by `clear` (skipClearance), so do the 6 edge
// midpoints, whose heights are then not computed: the exact height is affine, so a midpoint's
// lies between its ends', less the rounding of its position and of its height, which the
// clearance covers many times over. No child is skipped then (on the box, 98 % of the limit
// parents and 84 % of the nodes above them). clear = +infinity tests every point.
//
// `cleared` is set when the mask is 0 for that reason (or there is no half-space): then every
// descendant's mask is 0 too, and the walk does not compute them. A descendant's point is a
// convex combination of the node's corners up to one rounding of a midpoint per level (at most
// 2^-53 coordBound per coordinate each), so its computed height is at least the least corner's
// less (8 + levels) 2^-53 times the clearance's scale: far above h for any depth.
inline std::uint32_t skipMask(const SweepSkip& skip, double clear, const std::array<Vec3, 10>& pts,
                              bool& cleared) {
  cleared = true;
  if (skip.mode != SweepSkip::Mode::kHalfSpace) return 0;
  std::uint32_t low = 0;  // points in the skip half-space
  bool above = true;
  for (int k = 0; k < 4; ++k) {
    const double hk = skip.height(pts[k]);
    low |= static_cast<std::uint32_t>(hk <= skip.h) << k;
    above = above && hk > skip.h + clear;
  }
  cleared = above;
  if (above) return 0;
  for (int k = 4; k < 10; ++k)
    low |= static_cast<std::uint32_t>(skip.height(pts[k]) <= skip.h) << k;
  std::uint32_t skipped = 0;
  for (int c = 0; c < 8; ++c) {
    skipped |= static_cast<std::uint32_t>((low & kChildMask[c]) == kChildMask[c]) << c;
  }
  return skipped;
}

inline std::uint32_t skipMask(const SweepSkip& skip, double clear,
                              const std::array<Vec3, 10>& pts) {
  bool cleared = false;
  return skipMask(skip, clear, pts, cleared);
}

// segDist2(tool, centroid(child c's corners)) for the children c in `which`, the same operations
// in the same order (so the same bits: std::clamp(x, 0, 1) is min(max(x, 0), 1) for a finite x),
// and the centroids; the other entries are left as they are.
inline void centroidDist2(const CapsuleQuery& tool, const std::array<Vec3, 10>& pts,
                          std::uint32_t which, std::array<double, 8>& out,
                          std::array<double, 8>& gx, std::array<double, 8>& gy,
                          std::array<double, 8>& gz) {
  for (std::uint32_t w = which; w != 0; w &= w - 1) {
    const int c = std::countr_zero(w);
    const Vec3& q0 = pts[kChildPoint[c][0]];
    const Vec3& q1 = pts[kChildPoint[c][1]];
    const Vec3& q2 = pts[kChildPoint[c][2]];
    const Vec3& q3 = pts[kChildPoint[c][3]];
    gx[c] = 0.25 * (q0[0] + q1[0] + q2[0] + q3[0]);
    gy[c] = 0.25 * (q0[1] + q1[1] + q2[1] + q3[1]);
    gz[c] = 0.25 * (q0[2] + q1[2] + q2[2] + q3[2]);
  }
  const double ax = tool.a[0], ay = tool.a[1], az = tool.a[2];
  const double bx = tool.ab[0], by = tool.ab[1], bz = tool.ab[2];
  const double inv = tool.invL2;
  for (std::uint32_t w = which; w != 0; w &= w - 1) {
    const int c = std::countr_zero(w);
    const double px = gx[c] - ax, py = gy[c] - ay, pz = gz[c] - az;
    const double t = std::min(std::max((px * bx + py * by + pz * bz) * inv, 0.0), 1.0);
    const double qx = px - t * bx, qy = py - t * by, qz = pz - t * bz;
    out[c] = qx * qx + qy * qy + qz * qz;
  }
}

// FrontierWalk::centroidsOutside (erosion_walk.h): whether the plane normal to u, the direction
// from the axis point nearest the centroid g of the node p, separates the node scaled by 1/2
// about g (it holds the 8 children's centroids) from the capsule, with a margin of 1e-9 * mag.
// Sets g and u (u as FrontierWalk::axisOffset computes it).
inline bool childCentroidsOutside(const CapsuleQuery& tool, double mag,
                                  const std::array<Vec3, 4>& p, Vec3& g, Vec3& u) {
  g = centroid(p);
  const Vec3 ag = sub(g, tool.a);
  const double t = std::clamp(dot(ag, tool.ab) * tool.invL2, 0.0, 1.0);
  u = {ag[0] - t * tool.ab[0], ag[1] - t * tool.ab[1], ag[2] - t * tool.ab[2]};
  const double u2 = dot(u, u);
  // g inside the capsule (on the box, 46 % of the calls): the plane cannot separate. The mean of
  // the 4 heights below is g's, (g - a) . u = |u|^2 + t ab . u <= |u|^2 + maxS, so the test's
  // left side is at most |u| <= radius, up to a rounding (relative to mag, times |u|) far below
  // the margin. The same answer without the square root, the 4 heights and the division.
  if (!(u2 > tool.r2)) return false;
  const double ul = std::sqrt(u2);
  double minV = std::numeric_limits<double>::infinity();
  for (const Vec3& q : p) minV = std::min(minV, dot(sub(mid(g, q), tool.a), u));
  const double maxS = std::max(0.0, dot(tool.ab, u));
  return (minV - maxS) / ul > tool.radius + 1e-9 * mag;
}

}  // namespace tetdrill::core::hierarchy::frontier
