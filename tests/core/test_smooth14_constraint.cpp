// SPDX-License-Identifier: AGPL-3.0-or-later
// SmoothProjector::constraintOfSimplex (issue 16's update cost, session 14: a renderer's corner
// knows its root simplex as a mask, SurfaceShading::cornerSimplex) and constraintOf, which takes
// the mask from the weights: weights with the mask's zero pattern and any other values (negative,
// tiny, large) give the same constraint bit for bit (the number of planes and both normals), for
// every root of jittered meshes (boundary faces, boundary edges with one or two planes, boundary
// vertices with up to three) and every mask 1..15. What each constraint holds is checked through
// constraintOf by test_smooth_surface.cpp and test_smooth_guard.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>

#include "../core/oracle_geometry.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"

namespace tc = tetdrill::core;

namespace {

TEST(Smooth14Constraint, SimplexMaskEqualsWeights) {
  std::array<std::size_t, 4> byPlanes{};
  for (const std::uint32_t seed : {1u, 17u, 400u}) {
    tc::ErosionParams params;
    params.dMax = 2;
    tc::HierarchicalMesh mesh(
        tetdrill::oracle::makeJitteredKuhnMesh(3, 2, 2, 3.0, {0, 0, 0}, 0.25, seed), params);
    const tc::SmoothProjector proj(mesh, {});
    for (std::uint32_t r = 0; r < mesh.rootMesh().numTets(); ++r) {
      for (unsigned mask = 1; mask < 16; ++mask) {
        // Non-zero weights of every sign and size: only which ones are 0 may matter.
        constexpr std::array<double, 5> kNonZero = {1.0, -0.25, 1e-300, 0.7, -3.0};
        std::array<double, 4> b{};
        for (int j = 0; j < 4; ++j) {
          b[j] = (mask >> j) & 1u ? kNonZero[(r + mask + static_cast<unsigned>(j)) % 5] : 0.0;
        }
        const tc::SurfaceConstraint want = proj.constraintOf(r, b);
        const tc::SurfaceConstraint got =
            proj.constraintOfSimplex(r, static_cast<std::uint8_t>(mask));
        ++byPlanes[static_cast<std::size_t>(want.planes)];
        ASSERT_EQ(got.planes, want.planes) << "seed " << seed << " root " << r << " mask " << mask;
        // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bit for bit is the point
        ASSERT_EQ(std::memcmp(&got.normal, &want.normal, sizeof got.normal), 0)
            << "seed " << seed << " root " << r << " mask " << mask;
      }
    }
  }
  // Every kind of constraint occurs.
  for (std::size_t k = 0; k < byPlanes.size(); ++k) EXPECT_GT(byPlanes[k], 0u) << k << " planes";
}

}  // namespace
