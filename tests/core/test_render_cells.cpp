// SPDX-License-Identifier: AGPL-3.0-or-later
// Render cells (kRenderCellDepth) and forEachVisibleTriangle, against the slow paths:
// appendVisibleTriangles (checked by the volume/visibility oracles) gives the triangles, a full
// per-cell comparison before and after each step gives the cells that really changed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "oracle_scenarios.h"
#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill {
namespace {

using Tri = std::array<double, 9>;

/// Rotates a triangle so its smallest corner comes first (same orientation, canonical start).
/// Coordinates are rounded to 1e-9 mm: the slow path sums the barycentric terms in another
/// order (exact point merging), which may differ in the last bit.
Tri canonical(std::array<core::Vec3, 3> c) {
  for (auto& p : c)
    for (double& x : p) x = std::round(x * 1e9) / 1e9;
  int first = 0;
  for (int k = 1; k < 3; ++k)
    if (c[k] < c[first]) first = k;
  Tri t{};
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 3; ++d) t[3 * k + d] = c[(first + k) % 3][d];
  return t;
}

struct Collect final : core::VisibleTriangleSink {
  std::vector<core::VisibleTriangle> tris;
  void add(const core::VisibleTriangle& t) override { tris.push_back(t); }
};

std::vector<Tri> slowTriangles(const core::HierarchicalMesh& hm, std::uint32_t r) {
  core::SurfaceMesh s;
  hm.appendVisibleTriangles(r, s);
  std::vector<Tri> out;
  for (const auto& tri : s.triangles) {
    std::array<core::Vec3, 3> c;
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) c[k][d] = s.points[3 * tri[k] + d];
    out.push_back(canonical(c));
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Per root, per cell: the sorted triangles of that cell.
using CellState = std::vector<std::array<std::vector<Tri>, 64>>;

CellState cellState(const core::HierarchicalMesh& hm) {
  CellState st(hm.rootMesh().numTets());
  for (std::uint32_t r = 0; r < st.size(); ++r) {
    Collect c;
    hm.forEachVisibleTriangle(r, core::kAllRenderCells, c);
    for (const auto& t : c.tris)
      st[r][static_cast<std::size_t>(t.cell)].push_back(canonical(t.corners));
    for (auto& v : st[r]) std::sort(v.begin(), v.end());
  }
  return st;
}

TEST(RenderCells, AllCellsGiveExactlyTheRootsTrianglesWithConsistentBarycentrics) {
  for (const oracle::Scenario& s : oracle::oracleScenarios()) {
    SCOPED_TRACE(s.name);
    core::HierarchicalMesh hm(s.mesh, s.params);
    for (const auto& c : s.path) hm.erode(c);
    const core::TetMesh& m = hm.rootMesh();
    const core::Adjacency& adj = hm.adjacency();
    std::size_t boundary = 0, cut = 0;
    for (std::uint32_t r = 0; r < m.numTets(); ++r) {
      Collect all;
      hm.forEachVisibleTriangle(r, core::kAllRenderCells, all);
      std::vector<Tri> fast;
      for (const auto& t : all.tris) {
        ASSERT_EQ(t.root, r);
        ASSERT_GE(t.cell, 0);
        ASSERT_LT(t.cell, 64);
        fast.push_back(canonical(t.corners));
        // Corners are the barycentric combinations of the root's vertices.
        int zeroIn = -1;
        for (int j = 0; j < 4; ++j) {
          if (t.bary[0][j] == 0.0 && t.bary[1][j] == 0.0 && t.bary[2][j] == 0.0) zeroIn = j;
        }
        for (int k = 0; k < 3; ++k) {
          double sum = 0.0;
          for (int j = 0; j < 4; ++j) sum += t.bary[k][j];
          EXPECT_NEAR(sum, 1.0, 1e-12);
          for (int d = 0; d < 3; ++d) {
            double x = 0.0;
            for (int j = 0; j < 4; ++j) x += t.bary[k][j] * m.point(m.tets[r][j])[d];
            EXPECT_NEAR(x, t.corners[k][d], 1e-12);
          }
        }
        // A boundary triangle lies in a root face (opposite vertex zeroIn) without neighbour.
        if (t.onBoundary) {
          ++boundary;
          ASSERT_GE(zeroIn, 0);
          EXPECT_EQ(adj.faces[r][static_cast<std::size_t>(zeroIn)].tet, core::kNoTet);
        } else {
          ++cut;
        }
      }
      std::sort(fast.begin(), fast.end());
      EXPECT_EQ(fast, slowTriangles(hm, r)) << "root " << r;
      // One cell at a time gives the same triangles, each from the cell asked for.
      std::vector<Tri> byCell;
      for (int c = 0; c < 64; ++c) {
        Collect one;
        hm.forEachVisibleTriangle(r, std::uint64_t{1} << c, one);
        for (const auto& t : one.tris) {
          // Shallow leaves answer for every cell they cover but report their first one.
          if (t.cell != c) continue;
          byCell.push_back(canonical(t.corners));
        }
      }
      std::sort(byCell.begin(), byCell.end());
      EXPECT_EQ(byCell, fast) << "root " << r;
    }
    EXPECT_GT(boundary, 0U);
    EXPECT_GT(cut, 0U);
  }
}

TEST(RenderCells, StepsFlagEveryCellWhoseTrianglesChanged) {
  std::size_t flagged = 0, flaggedRootsCells = 0, changedCells = 0;
  for (const oracle::Scenario& s : oracle::oracleScenarios()) {
    SCOPED_TRACE(s.name);
    for (int budgeted = 0; budgeted < 2; ++budgeted) {
      core::HierarchicalMesh hm(s.mesh, s.params);
      CellState before = cellState(hm);
      std::size_t missed = 0;
      auto check = [&](const core::StepResult& res) {
        ASSERT_EQ(res.changedCells.size(), res.changedRoots.size());
        const CellState after = cellState(hm);
        std::map<std::uint32_t, std::uint64_t> mask;
        for (std::size_t i = 0; i < res.changedRoots.size(); ++i) {
          mask[res.changedRoots[i]] = res.changedCells[i];
          EXPECT_NE(res.changedCells[i], 0U);
          flagged += static_cast<std::size_t>(__builtin_popcountll(res.changedCells[i]));
          flaggedRootsCells += 64;
        }
        for (std::uint32_t r = 0; r < after.size(); ++r) {
          for (int c = 0; c < 64; ++c) {
            if (before[r][static_cast<std::size_t>(c)] == after[r][static_cast<std::size_t>(c)])
              continue;
            ++changedCells;
            const auto it = mask.find(r);
            if (it == mask.end() || !((it->second >> c) & 1u)) ++missed;
          }
        }
        before = after;
      };
      for (const auto& c : s.path) {
        if (budgeted) {
          core::ErosionBudget b;
          b.energyJ = 0.5;
          check(hm.erode(c, b));
        } else {
          check(hm.erode(c));
        }
      }
      // Loose chips removed by fragments() report their cells too.
      core::StepResult removed;
      hm.fragments(1e9, &removed);
      check(removed);
      EXPECT_EQ(missed, 0U);
    }
  }
  EXPECT_GT(changedCells, 0U);
  EXPECT_GT(flagged, 0U);
  EXPECT_GT(flaggedRootsCells, 0U);
}

// The point of cells: a small burr moving along a stroke through larger tets (as in the GUI)
// flags a part of each changed root, not all of it, and still every changed cell.
TEST(RenderCells, SmallBurrStrokeFlagsPartOfEachRoot) {
  core::ErosionParams params;
  params.dMax = 4;
  core::HierarchicalMesh hm(oracle::makeJitteredKuhnMesh(3, 3, 3, 4.0, {0, 0, 0}, 0.2, 5), params);
  CellState before = cellState(hm);
  std::size_t flagged = 0, total = 0, missed = 0;
  core::Vec3 prev{13.0, 6.0, 12.0};
  for (int i = 1; i <= 12; ++i) {
    const core::Vec3 c{13.0 - 0.5 * i, 6.0, 11.0};
    const core::StepResult res = hm.erode({prev, c, 1.0});
    prev = c;
    const CellState after = cellState(hm);
    std::map<std::uint32_t, std::uint64_t> mask;
    for (std::size_t k = 0; k < res.changedRoots.size(); ++k) {
      mask[res.changedRoots[k]] = res.changedCells[k];
      flagged += static_cast<std::size_t>(__builtin_popcountll(res.changedCells[k]));
      total += 64;
    }
    for (std::uint32_t r = 0; r < after.size(); ++r)
      for (std::size_t c2 = 0; c2 < 64; ++c2) {
        if (before[r][c2] == after[r][c2]) continue;
        const auto it = mask.find(r);
        if (it == mask.end() || !((it->second >> c2) & 1u)) {
          ++missed;
          ADD_FAILURE() << "step " << i << " root " << r << " cell " << c2 << " root listed "
                        << (it != mask.end()) << " before " << before[r][c2].size() << " after "
                        << after[r][c2].size();
        }
      }
    before = after;
  }
  EXPECT_EQ(missed, 0U);
  ASSERT_GT(total, 0U);
  EXPECT_LT(static_cast<double>(flagged), 0.5 * static_cast<double>(total));
}

}  // namespace
}  // namespace tetdrill
