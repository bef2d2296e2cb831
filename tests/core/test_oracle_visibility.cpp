// SPDX-License-Identifier: AGPL-3.0-or-later
// Oracle (b) of issue 3: a face of a remaining sub-tet is visible iff the union of the other
// remaining sub-tets does not cover it (paper §2.1), checked by brute force against the engine's
// visible surface, stats().visibleFaces and isBorderRoot().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "oracle_geometry.h"
#include "oracle_scenarios.h"

namespace tetdrill::oracle {
namespace {

struct BruteVisibility {
  double exposedArea = 0.0;
  std::uint64_t facesWithExposure = 0;
  std::set<std::uint32_t> borderRoots;
};

BruteVisibility bruteForce(const core::SubTetMesh& leaves, const SubTetIndex& idx, int dMax) {
  BruteVisibility out;
  for (std::size_t t = 0; t < idx.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      std::array<Vec3, 3> tri{};
      const Vec3 n = outwardNormal(idx.tet(t), f, &tri);
      const double nudge = 1e-4 * std::sqrt(triangleArea(tri[0], tri[1], tri[2]));
      const double a = exposedArea(idx, t, tri, n, idx.depth(t), dMax, nudge);
      out.exposedArea += a;
      if (a > 0) {
        ++out.facesWithExposure;
        out.borderRoots.insert(leaves.rootId[t]);
      }
    }
  }
  return out;
}

class OracleVisibility : public ::testing::TestWithParam<int> {};

TEST_P(OracleVisibility, VisibleFacesAreExactlyTheUncoveredOnes) {
  const Scenario s = oracleScenarios()[GetParam()];
  SCOPED_TRACE(s.name);
  core::HierarchicalMesh hm(s.mesh, s.params);
  runScenario(s, hm);
  const core::SubTetMesh leaves = hm.remainingSubTets();
  const core::SurfaceMesh surf = hm.visibleSurface();
  const SubTetIndex idx(leaves);
  const BruteVisibility brute = bruteForce(leaves, idx, s.params.dMax);

  const double area = surfaceArea(surf);
  EXPECT_NEAR(area, brute.exposedArea, 1e-9 * brute.exposedArea);
  EXPECT_EQ(hm.stats().visibleFaces, brute.facesWithExposure);

  // Every surface triangle is material on its inner side and empty space on its outer side.
  std::size_t wrongInside = 0, wrongOutside = 0, wrongRoot = 0;
  for (std::size_t i = 0; i < surf.triangles.size(); ++i) {
    const auto& t = surf.triangles[i];
    const Vec3 a = surfacePoint(surf, t[0]), b = surfacePoint(surf, t[1]),
               c = surfacePoint(surf, t[2]);
    const Vec3 cen = scale(add(add(a, b), c), 1.0 / 3.0);
    Vec3 n = cross(sub(b, a), sub(c, a));
    n = scale(n, 1.0 / norm(n));
    const double nudge = 1e-4 * std::sqrt(triangleArea(a, b, c));
    if (idx.containing(add(cen, scale(n, -nudge))).size() != 1) ++wrongInside;
    if (!idx.containing(add(cen, scale(n, nudge))).empty()) ++wrongOutside;
    // The triangle belongs to the root it names: its centroid lies in that root tet.
    const auto& root = s.mesh.tets.at(surf.rootId.at(i));
    const std::array<Vec3, 4> rv{s.mesh.point(root[0]), s.mesh.point(root[1]),
                                 s.mesh.point(root[2]), s.mesh.point(root[3])};
    const double vol = det3(sub(rv[1], rv[0]), sub(rv[2], rv[0]), sub(rv[3], rv[0]));
    const double b1 = det3(sub(cen, rv[0]), sub(rv[2], rv[0]), sub(rv[3], rv[0])) / vol;
    const double b2 = det3(sub(rv[1], rv[0]), sub(cen, rv[0]), sub(rv[3], rv[0])) / vol;
    const double b3 = det3(sub(rv[1], rv[0]), sub(rv[2], rv[0]), sub(cen, rv[0])) / vol;
    if (std::min({b1, b2, b3, 1 - b1 - b2 - b3}) < -1e-9) ++wrongRoot;
  }
  EXPECT_EQ(wrongRoot, 0U);
  EXPECT_EQ(wrongInside, 0U);
  EXPECT_EQ(wrongOutside, 0U);

  // Border roots (spatial hash, paper §3.2) and the per-root surface pieces agree with the whole.
  double perRootArea = 0.0;
  std::size_t borderMismatch = 0;
  for (std::uint32_t r = 0; r < s.mesh.numTets(); ++r) {
    core::SurfaceMesh piece;
    hm.appendVisibleTriangles(r, piece);
    perRootArea += surfaceArea(piece);
    if (hm.isBorderRoot(r) != (brute.borderRoots.count(r) > 0)) ++borderMismatch;
  }
  EXPECT_NEAR(perRootArea, area, 1e-9 * area);
  EXPECT_EQ(borderMismatch, 0U);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, OracleVisibility, ::testing::Range(0, kScenarioCount),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return oracleScenarios()[i.param].name;
                         });

// Before any erosion the brute force sees exactly the boundary of the root mesh.
TEST(OracleVisibilitySelfTest, UnerodedMeshExposesItsBoundaryOnly) {
  const core::TetMesh mesh = makeJitteredKuhnMesh(2, 2, 2, 1.0, {0, 0, 0}, 0.2, 5);
  core::HierarchicalMesh hm(mesh, {});
  const core::SubTetMesh leaves = hm.remainingSubTets();
  const SubTetIndex idx(leaves);
  const BruteVisibility brute = bruteForce(leaves, idx, 3);
  EXPECT_NEAR(brute.exposedArea, 6 * 4.0, 1e-9);
  EXPECT_EQ(brute.facesWithExposure, 2U * 6 * 4);  // 2 root faces per grid square, 4 squares/side
  // Dropping one sub-tet exposes new area: the oracle notices a wrong cover.
  core::SubTetMesh fewer = leaves;
  fewer.tets.erase(fewer.tets.begin() + 20);
  fewer.depth.erase(fewer.depth.begin() + 20);
  fewer.rootId.erase(fewer.rootId.begin() + 20);
  const SubTetIndex idx2(fewer);
  EXPECT_GT(bruteForce(fewer, idx2, 3).exposedArea, brute.exposedArea + 1e-3);
}

}  // namespace
}  // namespace tetdrill::oracle
