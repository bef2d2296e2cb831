// SPDX-License-Identifier: AGPL-3.0-or-later
// keptTets (io/src/tet_subset.h): the kept tets keep their corners, side arrays follow them, and
// the points are exactly the used ones in order of first use.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "tet_subset.h"

namespace tetdrill::io {
namespace {

core::TetMesh cubeWithSideArrays() {
  core::TetMesh m = core::makeCube12(4.0);
  m.points.insert(m.points.end(), {9.0, 9.0, 9.0});  // unused by any tet: must go
  m.density.clear();
  m.material.clear();
  for (std::size_t t = 0; t < m.numTets(); ++t) {
    m.density.push_back(100.0f + static_cast<float>(t));
    m.material.push_back(static_cast<std::int32_t>(t % 3));
  }
  return m;
}

TEST(KeptTets, KeepsCornersSideArraysAndOnlyUsedPointsInFirstUseOrder) {
  const core::TetMesh m = cubeWithSideArrays();
  std::vector<std::uint8_t> keep(m.numTets(), 0);
  for (std::size_t t = 0; t < m.numTets(); t += 3) keep[t] = 1;
  keep[m.numTets() - 1] = 1;
  const core::TetMesh k = keptTets(m, keep);
  std::size_t next = 0;
  std::vector<std::uint32_t> seen;
  for (std::size_t t = 0; t < m.numTets(); ++t) {
    if (!keep[t]) continue;
    ASSERT_LT(next, k.numTets());
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(k.point(k.tets[next][c]), m.point(m.tets[t][c]));
      // First use: a new point gets the next id, a seen one its earlier id.
      const std::uint32_t v = m.tets[t][c];
      std::size_t at = 0;
      while (at < seen.size() && seen[at] != v) ++at;
      if (at == seen.size()) seen.push_back(v);
      EXPECT_EQ(k.tets[next][c], at);
    }
    EXPECT_EQ(k.density[next], m.density[t]);
    EXPECT_EQ(k.material[next], m.material[t]);
    ++next;
  }
  EXPECT_EQ(next, k.numTets());
  EXPECT_EQ(k.numPoints(), seen.size());
  EXPECT_EQ(k.density.size(), k.numTets());
  EXPECT_EQ(k.material.size(), k.numTets());
}

TEST(KeptTets, KeepingAllDropsOnlyUnusedPoints) {
  const core::TetMesh m = cubeWithSideArrays();
  const core::TetMesh k = keptTets(m, std::vector<std::uint8_t>(m.numTets(), 1));
  EXPECT_EQ(k.numTets(), m.numTets());
  EXPECT_EQ(k.numPoints(), m.numPoints() - 1);
  EXPECT_EQ(k.density, m.density);
  EXPECT_EQ(k.material, m.material);
}

TEST(KeptTets, SideArraysOfAnotherLengthStayEmpty) {
  core::TetMesh m = cubeWithSideArrays();
  m.density.pop_back();
  m.material.clear();
  const core::TetMesh k = keptTets(m, std::vector<std::uint8_t>(m.numTets(), 1));
  EXPECT_TRUE(k.density.empty());
  EXPECT_TRUE(k.material.empty());
  const core::TetMesh none = keptTets(m, std::vector<std::uint8_t>(m.numTets(), 0));
  EXPECT_EQ(none.numTets(), 0u);
  EXPECT_EQ(none.numPoints(), 0u);
}

}  // namespace
}  // namespace tetdrill::io
