// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "tetdrill/core/error.h"
#include "tetdrill/core/tree_table.h"

namespace tetdrill::core {
namespace {

using Row = TreeTable::Row;

std::array<scheme::Lattice, 3> faceOf(const Row& r, int f) {
  std::array<scheme::Lattice, 3> out;
  for (int k = 0; k < 3; ++k) out[k] = r.vertices[scheme::faceSlotToVertex(f, k)];
  std::sort(out.begin(), out.end());
  return out;
}

TEST(TreeTable, TabledRowsEqualThePathComputation) {
  const TreeTable t(4);
  EXPECT_EQ(t.size(), 1u + 8 + 64 + 512 + 4096);
  for (std::uint64_t i = 0; i < t.size(); ++i) {
    ASSERT_EQ(t.row(i), TreeTable::computeRow(i)) << i;
  }
  // Below the tabled depth, row() computes from the path: consistent with one child step.
  std::uint64_t i = 0;
  Row r = TreeTable::rootRow();
  const int path[] = {5, 0, 7, 4, 2, 6, 1, 3, 4, 7, 5, 6};
  for (int c : path) {
    r = TreeTable::childRow(r, i, c);
    i = scheme::childIndex(i, c);
    ASSERT_EQ(t.row(i), r) << i;
  }
}

// Brute force: the same-level neighbour across a face is the node whose face has the same three
// lattice points; with none, the face lies on the root boundary.
TEST(TreeTable, NeighboursAgreeWithLatticeMatching) {
  const TreeTable t(3);
  std::uint64_t first = 0;
  for (int level = 0, count = 1; level <= 3; ++level, first += count, count *= 8) {
    for (std::uint64_t i = first; i < first + count; ++i) {
      const Row& r = t.row(i);
      for (int f = 0; f < 4; ++f) {
        const auto mine = faceOf(r, f);
        std::uint64_t found = TreeTable::kOutsideRoot;
        int foundFace = -1;
        for (std::uint64_t j = first; j < first + count; ++j) {
          if (j == i) continue;
          for (int g = 0; g < 4; ++g) {
            if (faceOf(t.row(j), g) == mine) {
              EXPECT_EQ(found, TreeTable::kOutsideRoot) << "face shared by 3 nodes";
              found = j;
              foundFace = g;
            }
          }
        }
        ASSERT_EQ(r.neighbour[f], found) << "node " << i << " face " << f;
        if (found == TreeTable::kOutsideRoot) {
          ASSERT_GE(r.rootFace[f], 0);
          for (const auto& p : mine) EXPECT_EQ(p[r.rootFace[f]], 0u);
          EXPECT_EQ(r.faceLabel[f], r.rootFace[f]);
          continue;
        }
        EXPECT_EQ(r.rootFace[f], -1);
        EXPECT_EQ(r.neighbourFace[f], foundFace);
        const Row& o = t.row(found);
        for (int k = 0; k < 4; ++k) {
          if (k == f) continue;
          EXPECT_EQ(r.vertices[k], o.vertices[r.neighbourMap[f][k]]);
        }
        EXPECT_EQ(r.neighbourMap[f][f], foundFace);
      }
      std::set<int> labels(r.faceLabel.begin(), r.faceLabel.end());
      EXPECT_EQ(labels.size(), 4u);
    }
  }
}

TEST(TreeTable, SignMatchesLatticeOrientation) {
  const TreeTable t(3);
  for (std::uint64_t i = 0; i < t.size(); ++i) {
    const Row& r = t.row(i);
    // Orientation of the lattice tet in barycentric space (first three coordinates).
    double m[3][3];
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        m[k][j] = static_cast<double>(r.vertices[k + 1][j + 1]) -
                  static_cast<double>(r.vertices[0][j + 1]);
      }
    }
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    EXPECT_EQ(det > 0 ? 1 : -1, r.sign) << i;
  }
}

TEST(TreeTable, SharedAndLimits) {
  EXPECT_EQ(TreeTable::shared(2), TreeTable::shared(2));
  EXPECT_THROW(TreeTable(7), InputError);
  EXPECT_THROW(TreeTable(-1), InputError);
}

}  // namespace
}  // namespace tetdrill::core
