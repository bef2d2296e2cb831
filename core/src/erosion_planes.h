// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: how a block's cached separating plane is packed into 32 bits (the plane
// skip of the frontier walk, erosion_walk.h; doc/02-erosion.md, "Cached separating planes").
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "hierarchy_state.h"

namespace tetdrill::core::hierarchy::frontier {

// The plane skip (doc/02-erosion.md, "Cached separating planes"): a block's plane packs a
// direction w (an index into an octahedral grid of kDirN x kDirN unit vectors) and a level s,
// quantized in steps of planeStep(h) from -h.planeRange; q = 0 is "no plane".
inline constexpr int kDirBits = 6;
inline constexpr std::uint32_t kDirN = 1u << kDirBits;
inline constexpr std::uint32_t kDirMask = kDirN * kDirN - 1;
inline constexpr int kLevelShift = 2 * kDirBits;
inline constexpr std::uint32_t kLevelMax = (1u << (32 - kLevelShift)) - 1;
inline double planeStep(const HierarchyState& h) {
  return 2.0 * h.planeRange / static_cast<double>(kLevelMax);
}

// The unit vector of direction index d (any index is a valid direction; the test only needs the
// stored and the tested w to be the same).
inline Vec3 computePlaneDirection(std::uint32_t d) {
  const std::uint32_t row = d / kDirN;  // the grid cell (d % kDirN, row)
  const double x0 = (static_cast<double>(d % kDirN) + 0.5) * (2.0 / kDirN) - 1.0;
  const double y0 = (static_cast<double>(row) + 0.5) * (2.0 / kDirN) - 1.0;
  const double z = 1.0 - std::abs(x0) - std::abs(y0);
  double x = x0, y = y0;
  if (z < 0) {
    x = (1.0 - std::abs(y0)) * (x0 < 0 ? -1.0 : 1.0);
    y = (1.0 - std::abs(x0)) * (y0 < 0 ? -1.0 : 1.0);
  }
  const double inv = 1.0 / std::sqrt(x * x + y * y + z * z);
  return {x * inv, y * inv, z * inv};
}
// The same from a table (kDirN^2 entries, made once).
struct PlaneDirections {
  std::array<Vec3, kDirN * kDirN> w;
  PlaneDirections() {
    for (std::uint32_t d = 0; d < kDirN * kDirN; ++d) w[d] = computePlaneDirection(d);
  }
};
inline const Vec3& planeDirection(std::uint32_t d) {
  static const PlaneDirections table;
  return table.w[d];
}
// The direction index nearest u (u != 0).
inline std::uint32_t planeDirectionIndex(const Vec3& u) {
  const double l1 = std::abs(u[0]) + std::abs(u[1]) + std::abs(u[2]);
  const double inv = 1.0 / l1;
  double x = u[0] * inv, y = u[1] * inv;
  if (u[2] < 0) {
    const double fx = (1.0 - std::abs(y)) * (x < 0 ? -1.0 : 1.0);
    const double fy = (1.0 - std::abs(x)) * (y < 0 ? -1.0 : 1.0);
    x = fx;
    y = fy;
  }
  const auto cell = [](double v) {
    // v in [-1, 1] (NaN-free: u != 0): truncation is the floor of a non-negative number.
    const int c = static_cast<int>((v + 1.0) * (0.5 * kDirN));
    return static_cast<std::uint32_t>(std::clamp(c, 0, static_cast<int>(kDirN) - 1));
  };
  return cell(y) * kDirN + cell(x);
}

}  // namespace tetdrill::core::hierarchy::frontier
