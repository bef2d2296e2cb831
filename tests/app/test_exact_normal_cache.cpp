// SPDX-License-Identifier: AGPL-3.0-or-later
// The exact faces' capsule normal cache (SurfaceShading::cachedCapsuleNormal, issue 16's shared
// update cost): one 64-byte slot per distinct corner of an extraction, a one-multiply hash, grown
// by rehashing. cornerNormals() through it must equal, bit for bit, the rule computed without any
// cache: capsuleNormal() at every corner of every triangle. Triangles are drawn from a pool of
// corners (each corner is asked many times, as an extraction asks it), the pool is larger than
// the table's first size (so it grows mid-extraction), roots alternate and capsules come between
// extractions (beginRoot() empties the table).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/render/surface_shading.h"

namespace tetdrill {
namespace {

// cornerNormals() of a cut triangle (not on the boundary) with capsuleNormal() asked afresh at
// each corner: the rule surface_shading.cpp applies, written out without its cache.
void uncachedCornerNormals(const render::SurfaceShading& s, const core::VisibleTriangle& t,
                           float out[9]) {
  const auto& c = t.corners;
  const double u[3] = {c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]};
  const double v[3] = {c[2][0] - c[0][0], c[2][1] - c[0][1], c[2][2] - c[0][2]};
  double fn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double fl = std::sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
  if (fl > 0.0)
    for (double& x : fn) x /= fl;
  for (int k = 0; k < 3; ++k) {
    double n[3] = {fn[0], fn[1], fn[2]};
    double hn[3] = {0.0, 0.0, 0.0};
    const double hw = s.capsuleNormal(c[k].data(), hn);
    if (hw > 0.0)
      for (int d = 0; d < 3; ++d) n[d] = (1.0 - hw) * fn[d] + hw * hn[d];
    double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (l <= 1e-12) {
      for (int d = 0; d < 3; ++d) n[d] = fn[d];
      l = 1.0;
    }
    for (int d = 0; d < 3; ++d) out[3 * k + d] = static_cast<float>(n[d] / l);
  }
}

TEST(ExactNormalCache, CornerNormalsEqualTheUncachedRuleBitForBit) {
  core::TetMesh m = core::makeCube12();  // [-5, 5]^3
  core::validateAndOrient(m, "cube12");
  core::ErosionParams p;
  p.dMax = 6;
  const core::HierarchicalMesh mesh(std::move(m), p);
  render::SurfaceShading shading;
  shading.setRoots(mesh);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  core::Vec3 at{-4.0, 0.3, -0.2};
  for (int i = 0; i < 24; ++i) {  // a stroke through the middle, radii 0.8..1.6 mm
    const core::Vec3 next{at[0] + 0.35, at[1] + 0.1 * u(rng), at[2] + 0.1 * u(rng)};
    shading.addCapsule({at, next, 1.2 + 0.4 * u(rng)});
    at = next;
  }
  // Corners on a grid near the stroke (the cache keys exact positions: many coincide).
  std::vector<core::Vec3> pool;
  for (int i = 0; i < 6000; ++i) {
    pool.push_back({std::round(u(rng) * 4.5 * 64.0) / 64.0, std::round(u(rng) * 2.5 * 64.0) / 64.0,
                    std::round(u(rng) * 2.5 * 64.0) / 64.0});
  }
  std::size_t blended = 0, plain = 0, checked = 0;
  for (int pass = 0; pass < 3; ++pass) {
    // A new capsule between extractions changes the normals near it: entries kept from before
    // would be stale.
    shading.addCapsule({{-1.0 + pass, 0.0, 0.0}, {-0.5 + pass, 0.2, 0.1}, 1.0});
    for (const std::uint32_t root : {0u, 5u, 11u}) {
      shading.beginRoot(root);
      // 20,000 triangles over 6,000 corners: the table (4,096 slots, half full at most) grows.
      for (int n = 0; n < 20000; ++n) {
        core::VisibleTriangle t;
        t.root = root;
        t.cell = 0;
        t.onBoundary = false;
        for (int k = 0; k < 3; ++k) t.corners[k] = pool[rng() % pool.size()];
        float got[9], want[9];
        shading.cornerNormals(t, got);
        uncachedCornerNormals(shading, t, want);
        ASSERT_EQ(std::memcmp(got, want, sizeof got), 0)
            << "pass " << pass << " root " << root << " triangle " << n;
        ++checked;
        for (int k = 0; k < 3; ++k) {
          double hn[3];
          (shading.capsuleNormal(t.corners[k].data(), hn) > 0.0 ? blended : plain) += 1;
        }
      }
    }
  }
  EXPECT_EQ(checked, 180000u);
  // Both kinds of corner: blended towards a capsule and left with the face normal.
  EXPECT_GT(blended, 50000u);
  EXPECT_GT(plain, 50000u);
}

}  // namespace
}  // namespace tetdrill
