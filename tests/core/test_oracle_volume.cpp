// SPDX-License-Identifier: AGPL-3.0-or-later
// Oracle (a) of issue 3: after random tool paths, remaining volume = sum of sub-tet volumes =
// signed volume enclosed by the visible surface (divergence theorem), and that surface is closed.
#include <gtest/gtest.h>

#include <algorithm>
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

  // Red refinement halves every edge: a sub-tet at depth d has 1/8^d of its root's volume, is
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
  std::size_t wrongDensity = 0;
  for (std::size_t t = 0; t < leaves.tets.size(); ++t) {
    if (!s.mesh.density.empty() && leaves.density[t] != s.mesh.density[leaves.rootId[t]]) {
      ++wrongDensity;
    }
  }
  EXPECT_EQ(wrongDensity, 0U);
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

/// Per root: its live leaves (node indices) and its exposed triangles (coordinates), sorted.
struct RootState {
  std::vector<std::uint64_t> leaves;
  std::vector<std::array<double, 9>> triangles;
  bool operator==(const RootState&) const = default;
};

std::vector<RootState> rootStates(const core::HierarchicalMesh& hm, std::size_t roots) {
  std::vector<RootState> out(roots);
  const core::SubTetMesh m = hm.remainingSubTets();
  for (std::size_t t = 0; t < m.tets.size(); ++t) out[m.rootId[t]].leaves.push_back(m.nodeIndex[t]);
  for (std::uint32_t r = 0; r < roots; ++r) {
    std::sort(out[r].leaves.begin(), out[r].leaves.end());
    core::SurfaceMesh piece;
    hm.appendVisibleTriangles(r, piece);
    for (const auto& tri : piece.triangles) {
      std::array<double, 9> c{};
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) c[3 * k + d] = piece.points[3 * tri[k] + d];
      out[r].triangles.push_back(c);
    }
    std::sort(out[r].triangles.begin(), out[r].triangles.end());
  }
  return out;
}

// Incremental rendering relies on StepResult: every root whose leaves or exposed triangles
// changed is reported, nothing else is, and the step's removed volume is the volume difference.
TEST_P(OracleVolume, StepReportsExactlyTheChangedRoots) {
  const Scenario s = oracleScenarios()[GetParam()];
  SCOPED_TRACE(s.name);
  core::HierarchicalMesh hm(s.mesh, s.params);
  const std::size_t roots = s.mesh.numTets();
  std::vector<RootState> before = rootStates(hm, roots);
  std::size_t missed = 0, extra = 0, unsorted = 0;
  for (const auto& c : s.path) {
    const double v0 = hm.remainingVolumeMm3();
    const core::StepResult r = hm.erode(c);
    EXPECT_NEAR(v0 - hm.remainingVolumeMm3(), r.removedVolumeMm3, 1e-9 * hm.initialVolumeMm3());
    if (!std::is_sorted(r.changedRoots.begin(), r.changedRoots.end())) ++unsorted;
    std::vector<RootState> after = rootStates(hm, roots);
    for (std::uint32_t k = 0; k < roots; ++k) {
      const bool reported = std::binary_search(r.changedRoots.begin(), r.changedRoots.end(), k);
      const bool changed = !(before[k] == after[k]);
      if (changed && !reported) ++missed;
      if (!changed && reported) ++extra;
    }
    before = std::move(after);
  }
  EXPECT_EQ(missed, 0U);
  EXPECT_EQ(extra, 0U);
  EXPECT_EQ(unsorted, 0U);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, OracleVolume, ::testing::Range(0, kScenarioCount),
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
