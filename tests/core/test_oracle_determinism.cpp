// SPDX-License-Identifier: AGPL-3.0-or-later
// Oracle (e) of issue 3: the same input gives byte-identical output (sub-tets, surface, session),
// and a copy (undo snapshot) continues exactly as the original.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "oracle_scenarios.h"

namespace tetdrill::oracle {
namespace {

template <typename T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expectIdentical(const core::HierarchicalMesh& x, const core::HierarchicalMesh& y) {
  const core::SubTetMesh a = x.remainingSubTets(), b = y.remainingSubTets();
  EXPECT_TRUE(sameBytes(a.points, b.points));
  EXPECT_TRUE(sameBytes(a.tets, b.tets));
  EXPECT_TRUE(sameBytes(a.rootId, b.rootId));
  EXPECT_TRUE(sameBytes(a.depth, b.depth));
  EXPECT_TRUE(sameBytes(a.nodeIndex, b.nodeIndex));
  EXPECT_TRUE(sameBytes(a.density, b.density));
  const core::SurfaceMesh s = x.visibleSurface(), t = y.visibleSurface();
  EXPECT_TRUE(sameBytes(s.points, t.points));
  EXPECT_TRUE(sameBytes(s.triangles, t.triangles));
  EXPECT_TRUE(sameBytes(s.rootId, t.rootId));
  const core::HierarchyStats p = x.stats(), q = y.stats();
  EXPECT_EQ(p.nodes, q.nodes);
  EXPECT_EQ(p.leaves, q.leaves);
  EXPECT_EQ(p.visibleFaces, q.visibleFaces);
  EXPECT_EQ(x.remainingVolumeMm3(), y.remainingVolumeMm3());
  std::ostringstream sx, sy;
  x.save(sx);
  y.save(sy);
  EXPECT_EQ(sx.str(), sy.str());
}

class OracleDeterminism : public ::testing::TestWithParam<int> {};

TEST_P(OracleDeterminism, SameInputSameBytes) {
  const Scenario s = oracleScenarios()[GetParam()];
  SCOPED_TRACE(s.name);
  core::HierarchicalMesh first(s.mesh, s.params), second(s.mesh, s.params);
  std::vector<core::StepResult> r1, r2;
  for (const auto& c : s.path) r1.push_back(first.erode(c));
  for (const auto& c : s.path) r2.push_back(second.erode(c));
  ASSERT_EQ(r1.size(), r2.size());
  for (std::size_t i = 0; i < r1.size(); ++i) {
    EXPECT_EQ(r1[i].changedRoots, r2[i].changedRoots);
    EXPECT_EQ(r1[i].removedVolumeMm3, r2[i].removedVolumeMm3);
    EXPECT_EQ(r1[i].erasedNodes, r2[i].erasedNodes);
    EXPECT_EQ(r1[i].refinedNodes, r2[i].refinedNodes);
  }
  expectIdentical(first, second);
}

TEST_P(OracleDeterminism, SnapshotContinuesLikeTheOriginal) {
  const Scenario s = oracleScenarios()[GetParam()];
  SCOPED_TRACE(s.name);
  core::HierarchicalMesh original(s.mesh, s.params);
  const std::size_t half = s.path.size() / 2;
  for (std::size_t i = 0; i < half; ++i) original.erode(s.path[i]);
  core::HierarchicalMesh snapshot = original;  // undo copy
  const double before = snapshot.remainingVolumeMm3();
  for (std::size_t i = half; i < s.path.size(); ++i) original.erode(s.path[i]);
  EXPECT_EQ(snapshot.remainingVolumeMm3(), before);  // the copy is independent
  for (std::size_t i = half; i < s.path.size(); ++i) snapshot.erode(s.path[i]);
  expectIdentical(original, snapshot);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, OracleDeterminism, ::testing::Range(0, kScenarioCount),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return oracleScenarios()[i.param].name;
                         });

}  // namespace
}  // namespace tetdrill::oracle
