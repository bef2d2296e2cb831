// SPDX-License-Identifier: AGPL-3.0-or-later
// The smooth cut surface (issue 16) is free of self-intersections: random balls and strokes on
// cube12, each checked by the brute-force pair oracle (smooth_surface_checks.h); the oracle finds
// planted defects, and the surface without the separation step (the broken variant) fails it.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include "smooth_surface_checks.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tc = tetdrill::core;
using namespace tetdrill::smooth_checks;  // NOLINT(google-build-using-namespace)

namespace {

tc::SurfaceMesh mesh(std::vector<double> points, std::vector<std::array<std::uint32_t, 3>> tris) {
  tc::SurfaceMesh s;
  s.points = std::move(points);
  s.triangles = std::move(tris);
  return s;
}

TEST(SmoothSurfaceSelfIntersections, OracleFindsPlantedContacts) {
  // Apart: a corner of one on the other's edge (touching, not crossing).
  EXPECT_EQ(badPairs(mesh({0, 0, 0, 2, 0, 0, 0, 2, 0, 1, 0, 0, 1, -1, 1, 1, 1, 1},
                          {{0, 1, 2}, {3, 4, 5}}))
                .touching,
            1u);
  // A corner of one on the other's interior (counted as crossing: the edge ends in it).
  const PairCounts onFace = badPairs(
      mesh({0, 0, 0, 2, 0, 0, 0, 2, 0, 0.5, 0.5, 0, 1, 1, 1, 0.5, 1.5, 1}, {{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(onFace.crossing + onFace.touching, 1u);
  // Apart by 1e-3: fine.
  const PairCounts apart = badPairs(mesh(
      {0, 0, 0, 2, 0, 0, 0, 2, 0, 0.5, 0.5, 1e-3, 1, 1, 1, 0.5, 1.5, 1}, {{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(apart.touching + apart.crossing, 0u);
  // Crossing.
  EXPECT_EQ(badPairs(mesh({0, 0, 0, 2, 0, 0, 0, 2, 0, 0.5, 0.5, -1, 0.5, 0.5, 1, 3, 3, 1},
                          {{0, 1, 2}, {3, 4, 5}}))
                .crossing,
            1u);
  // A shared corner, the two triangles in one plane, overlapping: touching.
  EXPECT_EQ(badPairs(mesh({0, 0, 0, 2, 0, 0, 0, 2, 0, 2, 1, 0, 1, 2, 0}, {{0, 1, 2}, {0, 3, 4}}))
                .touching,
            1u);
  // A shared corner, one plane, side by side: fine.
  const PairCounts fan =
      badPairs(mesh({0, 0, 0, 2, 0, 0, 0, 2, 0, 0, -2, 0, -2, 0, 0}, {{0, 1, 2}, {0, 3, 4}}));
  EXPECT_EQ(fan.touching + fan.crossing, 0u);
  // A shared edge, folded flat onto each other: touching; opened to 90 degrees: fine.
  EXPECT_EQ(
      badPairs(mesh({0, 0, 0, 2, 0, 0, 1, 1, 0, 1.5, 0.5, 0}, {{0, 1, 2}, {1, 0, 3}})).touching,
      1u);
  const PairCounts open =
      badPairs(mesh({0, 0, 0, 2, 0, 0, 1, 1, 0, 1, 0, 1}, {{0, 1, 2}, {1, 0, 3}}));
  EXPECT_EQ(open.touching + open.crossing, 0u);
}

TEST(SmoothSurfaceSelfIntersections, WithoutTheSeparationTheBallFails) {
  // The broken variant: the d_max 5 ball of the issue without the separation step keeps the two
  // wedges at each split edge pressed onto one sphere; the oracle must see it.
  tc::ErosionParams params;
  params.dMax = 5;
  tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
  const tc::Capsule cap{{0.3, -0.2, 0.1}, {0.3, -0.2, 0.1}, 2.0};
  hm.erode(cap);
  tc::SmoothSurfaceParams off;
  off.separationRounds = 0;
  const tc::SurfaceMesh broken = tc::smoothSurface(hm, {&cap, 1}, off);
  const PairCounts bad = badPairs(broken);
  std::printf("ball d5 without the separation: %zu crossing, %zu touching pairs\n", bad.crossing,
              bad.touching);
  EXPECT_TRUE(closedManifoldOriented(broken));
  EXPECT_GT(bad.crossing + bad.touching, 0u);
  const PairCounts fixed = badPairs(tc::smoothSurface(hm, {&cap, 1}));
  EXPECT_EQ(fixed.crossing + fixed.touching, 0u);
}

// Random balls and strokes at d_max 4 on cube12 (fixed seed): each smooth surface is closed,
// manifold, oriented, encloses the remaining volume and has no crossing or touching pair.
TEST(SmoothSurfaceSelfIntersections, RandomBallsAndStrokes) {
  std::mt19937_64 rng(1616);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  std::size_t offended = 0;
  for (int n = 0; n < 8; ++n) {
    tc::ErosionParams params;
    params.dMax = 4;
    tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
    std::vector<tc::Capsule> caps;
    if (n % 2 == 0) {
      // A ball, anywhere from deep inside to cutting a face or an edge of the cube.
      const tc::Vec3 c{in(-5.0, 5.0), in(-5.0, 5.0), in(-5.0, 5.0)};
      caps.push_back({c, c, in(1.0, 2.5)});
    } else {
      // A stroke: a random walk of 6 to 12 capsules from above the top face, going in.
      tc::Vec3 p{in(-4.0, 4.0), in(-4.0, 4.0), in(4.0, 6.0)};
      const double r = in(0.8, 2.0);
      const int steps = 6 + static_cast<int>(7 * u(rng));
      for (int k = 0; k < steps; ++k) {
        const tc::Vec3 q = tc::add(p, {in(-1.0, 1.0), in(-1.0, 1.0), in(-1.0, 0.3)});
        caps.push_back({p, q, r});
        p = q;
      }
    }
    for (const tc::Capsule& c : caps) hm.erode(c);
    if (hm.remainingVolumeMm3() >= hm.initialVolumeMm3()) continue;
    tc::SmoothSurfaceStats st;
    const tc::SurfaceMesh smooth = tc::smoothSurface(hm, hm.visibleSurface(), caps, {}, &st);
    const PairCounts bad = badPairs(smooth);
    const PairCounts badStl = badPairs(roundedToFloat(smooth));
    const double remaining = hm.remainingVolumeMm3();
    const double volume = enclosedVolume(smooth);
    std::printf(
        "case %d (%s, %zu capsules): %zu triangles, volume %+.3f %%, %zu offending -> "
        "%zu crossing, %zu touching (float %zu, %zu), %zu vertices relaxed\n",
        n, n % 2 == 0 ? "ball" : "stroke", caps.size(), smooth.triangles.size(),
        100.0 * (volume / remaining - 1.0), st.offendingBefore, bad.crossing, bad.touching,
        badStl.crossing, badStl.touching, st.relaxedVertices);
    offended += st.offendingBefore;
    EXPECT_TRUE(closedManifoldOriented(smooth)) << "case " << n;
    EXPECT_EQ(bad.crossing, 0u) << "case " << n;
    EXPECT_EQ(bad.touching, 0u) << "case " << n;
    EXPECT_EQ(badStl.crossing + badStl.touching, 0u) << "case " << n;
    EXPECT_EQ(st.offendingAtEnd, 0u) << "case " << n;
    EXPECT_NEAR(volume, remaining, 0.005 * remaining) << "case " << n;
  }
  EXPECT_GT(offended, 0u);  // the cases need the separation (they test something)
}

}  // namespace
