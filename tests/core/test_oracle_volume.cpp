// SPDX-License-Identifier: AGPL-3.0-or-later
// Oracle (a) of issue 3: after random tool paths, remaining volume = sum of leaves-tet volumes =
// signed volume enclosed by the visible surface (divergence theorem), and that surface is closed.
#include <gtest/gtest.h>

#include <cmath>

#include "oracle_geometry.h"
#include "oracle_scenarios.h"

namespace tetdrill::oracle {
namespace {

class OracleVolume : public ::testing::TestWithParam<int> {};

TEST_P(OracleVolume, RemainingVolumeAgreesThreeWaysAndSurfaceIsClosed) {
  const Scenario s = oracleScenarios()[GetParam()];
  SCOPED_TRACE(s.name);
  core::HierarchicalMesh hm(s.mesh, s.params);
  const double initial = hm.initialVolumeMm3();
  EXPECT_NEAR(initial, core::totalVolume(s.mesh), 1e-9 * initial);
  const double removed = runScenario(s, hm);

  const core::SubTetMesh leaves = hm.remainingSubTets();
  const core::SurfaceMesh surf = hm.visibleSurface();
  const double remaining = hm.remainingVolumeMm3();
  const double fromSubTets = sumOfSubTetVolumes(leaves);
  const double fromSurface = enclosedVolume(surf);
  // The path must actually erode something, and leave something, or the test proves little.
  ASSERT_GT(removed, 0.02 * initial);
  ASSERT_GT(remaining, 0.05 * initial);
  const double tol = 1e-9 * remaining;
  EXPECT_NEAR(remaining, fromSubTets, tol);
  EXPECT_NEAR(remaining, fromSurface, tol);
  EXPECT_NEAR(initial - removed, remaining, 1e-9 * initial);

  const core::HierarchyStats st = hm.stats();
  EXPECT_EQ(st.liveLeaves, leaves.tets.size());
  EXPECT_GE(st.leaves, st.liveLeaves);
  EXPECT_GE(st.nodes, st.leaves);
  ASSERT_EQ(leaves.rootId.size(), leaves.tets.size());
  ASSERT_EQ(leaves.depth.size(), leaves.tets.size());
  ASSERT_EQ(leaves.nodeIndex.size(), leaves.tets.size());
  ASSERT_EQ(leaves.density.size(), leaves.tets.size());

  // Red refinement halves every edge: a leaves-tet at depth d has 1/8^d of its root's volume, is
  // positively oriented and lies inside its root.
  std::size_t badVolume = 0, outsideRoot = 0, badDepth = 0;
  for (std::size_t t = 0; t < leaves.tets.size(); ++t) {
    auto p = [&](int k) {
      const auto v = leaves.tets[t][k];
      return Vec3{leaves.points[3 * v], leaves.points[3 * v + 1], leaves.points[3 * v + 2]};
    };
    const auto& root = s.mesh.tets.at(leaves.rootId[t]);
    const std::array<Vec3, 4> rv{s.mesh.point(root[0]), s.mesh.point(root[1]),
                                 s.mesh.point(root[2]), s.mesh.point(root[3])};
    const double rootVol = std::abs(core::signedVolume(rv[0], rv[1], rv[2], rv[3]));
    const double vol = core::signedVolume(p(0), p(1), p(2), p(3));
    if (leaves.depth[t] > s.params.dMax) ++badDepth;
    if (!(std::abs(vol - rootVol / std::pow(8.0, leaves.depth[t])) <= 1e-9 * rootVol)) ++badVolume;
    for (int k = 0; k < 4; ++k) {
      const Vec3 q = p(k);
      const double det = det3(sub(rv[1], rv[0]), sub(rv[2], rv[0]), sub(rv[3], rv[0]));
      const double b1 = det3(sub(q, rv[0]), sub(rv[2], rv[0]), sub(rv[3], rv[0])) / det;
      const double b2 = det3(sub(rv[1], rv[0]), sub(q, rv[0]), sub(rv[3], rv[0])) / det;
      const double b3 = det3(sub(rv[1], rv[0]), sub(rv[2], rv[0]), sub(q, rv[0])) / det;
      if (std::min({b1, b2, b3, 1 - b1 - b2 - b3}) < -1e-12) ++outsideRoot;
    }
  }
  EXPECT_EQ(badVolume, 0U);
  EXPECT_EQ(outsideRoot, 0U);
  EXPECT_EQ(badDepth, 0U);

  // Closed and outward: no zero-area triangle, every elementary edge balanced.
  ASSERT_EQ(surf.rootId.size(), surf.triangles.size());
  std::size_t degenerate = 0;
  for (const auto& t : surf.triangles) {
    if (!(triangleArea(surfacePoint(surf, t[0]), surfacePoint(surf, t[1]),
                       surfacePoint(surf, t[2])) > 1e-14)) {
      ++degenerate;
    }
  }
  EXPECT_EQ(degenerate, 0U);
  std::size_t nonManifold = 0;
  EXPECT_EQ(unbalancedEdges(surf, &nonManifold), 0U);
  RecordProperty("non_manifold_edges", static_cast<int>(nonManifold));
}

INSTANTIATE_TEST_SUITE_P(Scenarios, OracleVolume, ::testing::Range(0, 5),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return oracleScenarios()[i.param].name;
                         });

// The oracle itself must be able to fail: an open surface (one triangle dropped) and a surface
// with a flipped triangle are detected.
TEST(OracleVolumeSelfTest, DetectsOpenAndFlippedSurfaces) {
  core::HierarchicalMesh hm(core::makeCube12(10.0), {});
  core::SurfaceMesh s = hm.visibleSurface();
  ASSERT_FALSE(s.triangles.empty());
  EXPECT_EQ(unbalancedEdges(s), 0U);
  EXPECT_NEAR(enclosedVolume(s), 1000.0, 1e-9);
  core::SurfaceMesh open = s;
  open.triangles.pop_back();
  EXPECT_GT(unbalancedEdges(open), 0U);
  core::SurfaceMesh flipped = s;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_GT(unbalancedEdges(flipped), 0U);
}

}  // namespace
}  // namespace tetdrill::oracle
