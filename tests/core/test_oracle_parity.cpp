// SPDX-License-Identifier: AGPL-3.0-or-later
// Oracle (c) of issue 3: a random point is inside remaining material iff a ray from it crosses
// the visible surface an odd number of times; remaining sub-tets never overlap.
#include <gtest/gtest.h>

#include <random>

#include "oracle_geometry.h"
#include "oracle_scenarios.h"

namespace tetdrill::oracle {
namespace {

class OracleParity : public ::testing::TestWithParam<int> {};

TEST_P(OracleParity, RayParityMatchesPointInSubTet) {
  const Scenario s = oracleScenarios()[GetParam()];
  SCOPED_TRACE(s.name);
  core::HierarchicalMesh hm(s.mesh, s.params);
  runScenario(s, hm);
  const core::SubTetMesh leaves = hm.remainingSubTets();
  const core::SurfaceMesh surf = hm.visibleSurface();
  const SubTetIndex idx(leaves);

  std::mt19937_64 rng(20061 + GetParam());
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int tested = 0, inside = 0, mismatches = 0, overlaps = 0, skipped = 0;
  for (int n = 0; n < 600; ++n) {
    Vec3 p{};
    for (int d = 0; d < 3; ++d) p[d] = s.lo[d] - 0.5 + u01(rng) * (s.hi[d] - s.lo[d] + 1.0);
    // Points within a hair of a sub-tet face are ambiguous: skip them.
    const auto loose = idx.containing(p, 1e-9);
    const auto strict = idx.containing(p, -1e-9);
    if (loose.size() != strict.size()) {
      ++skipped;
      continue;
    }
    if (strict.size() > 1) ++overlaps;
    int crossings = -1;
    for (int attempt = 0; attempt < 20 && crossings < 0; ++attempt) {
      const Vec3 dir{gauss(rng), gauss(rng), gauss(rng)};
      crossings = rayCrossings(surf, p, dir);
    }
    if (crossings < 0) {
      ++skipped;
      continue;
    }
    ++tested;
    const bool in = !strict.empty();
    inside += in ? 1 : 0;
    if (in != (crossings % 2 == 1)) ++mismatches;
  }
  EXPECT_EQ(overlaps, 0);
  EXPECT_EQ(mismatches, 0);
  // Enough of both kinds of points, or the test is vacuous.
  EXPECT_GT(tested, 500);
  EXPECT_GT(inside, 50);
  EXPECT_GT(tested - inside, 50);
  EXPECT_LT(skipped, 50);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, OracleParity, ::testing::Range(0, kScenarioCount),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return oracleScenarios()[i.param].name;
                         });

// Crossing counts on the uneroded cube: the ray test itself is right.
TEST(OracleParitySelfTest, RayCrossingsOfTheCube) {
  core::HierarchicalMesh hm(core::makeCube12(10.0), {});
  const core::SurfaceMesh s = hm.visibleSurface();
  EXPECT_EQ(rayCrossings(s, {0.1, 0.2, 0.3}, {0.3, 0.5, 0.7}), 1);
  EXPECT_EQ(rayCrossings(s, {6.0, 0.2, 0.3}, {-1.0, 0.11, 0.07}), 2);
  EXPECT_EQ(rayCrossings(s, {6.0, 0.2, 0.3}, {1.0, 0.11, 0.07}), 0);
}

}  // namespace
}  // namespace tetdrill::oracle
