// SPDX-License-Identifier: AGPL-3.0-or-later
// The memo path's shortcut (issue 16's update cost, SurfaceShading::CornerMemo::unit): a cut
// triangle whose three corners take their capsule normals alone (weight exactly 1) shows the
// normals kept in the memos, formed once, without the face normal. cornerNormals() with memos
// must equal cornerNormals() without them (the blend and normalisation per triangle), bit for
// bit, for every visible cut triangle of an eroded mesh, after the first capsules and again after
// later ones (the memos brought up to date, not computed afresh); and the shortcut must be taken
// (most cut corners lie within one band of a capsule). Label `render`.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <map>
#include <vector>

#include "../core/oracle_geometry.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/render/surface_shading.h"

namespace tetdrill {
namespace {

struct Collect final : core::VisibleTriangleSink {
  std::vector<core::VisibleTriangle> tris;
  void add(const core::VisibleTriangle& t) override { tris.push_back(t); }
};

struct Counts {
  std::size_t triangles = 0;  ///< cut triangles compared
  std::size_t differ = 0;     ///< with a normal whose bits differ
  std::size_t unit = 0;       ///< with all three memos unit (the shortcut)
};

/// Shades every cut triangle of every root twice: without memos and with the memos of `memos`
/// (one per root and exact corner, kept across calls as a renderer keeps them).
Counts compare(const core::HierarchicalMesh& mesh, const render::SurfaceShading& shading,
               std::vector<std::map<core::Vec3, render::SurfaceShading::CornerMemo>>& memos) {
  Counts n;
  for (std::uint32_t r = 0; r < mesh.rootMesh().numTets(); ++r) {
    Collect c;
    mesh.forEachVisibleTriangle(r, core::kAllRenderCells, c);
    for (const core::VisibleTriangle& t : c.tris) {
      if (t.onBoundary) continue;
      float plain[9], memo[9];
      shading.beginRoot(r);
      shading.cornerNormals(t, plain);
      render::SurfaceShading::CornerMemo* m[3];
      for (int k = 0; k < 3; ++k) {
        auto [it, added] = memos[r].try_emplace(t.corners[k]);
        if (added) it->second.simplex = render::SurfaceShading::cornerSimplex(t, k);
        m[k] = &it->second;
      }
      shading.beginRoot(r);
      shading.cornerNormals(t, memo, m);
      ++n.triangles;
      if (m[0]->unit && m[1]->unit && m[2]->unit) ++n.unit;
      // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bit for bit is the point
      if (std::memcmp(plain, memo, sizeof plain) != 0) ++n.differ;
    }
  }
  return n;
}

TEST(SmoothUnitNormals, MemoShortcutEqualsBlendPerTriangle) {
  for (const std::uint32_t seed : {7u, 41u, 613u}) {
    core::ErosionParams params;
    params.dMax = 4;
    core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, seed),
                                params);
    const std::vector<core::Capsule> path =
        oracle::randomCapsules(16, {0, 0, 5}, {12, 12, 8}, 0.5, 0.4, 1.8, 2.5, seed);
    render::SurfaceShading shading;
    shading.setRoots(mesh);
    std::vector<std::map<core::Vec3, render::SurfaceShading::CornerMemo>> memos(
        mesh.rootMesh().numTets());
    Counts total;
    for (std::size_t i = 0; i < path.size(); ++i) {
      mesh.erode(path[i]);
      shading.addCapsule(path[i]);
      if (i % 4 != 3) continue;  // memos made after 4 capsules, brought up to date later
      const Counts n = compare(mesh, shading, memos);
      EXPECT_EQ(n.differ, 0u) << "seed " << seed << " after " << i + 1 << " capsules";
      total.triangles += n.triangles;
      total.unit += n.unit;
    }
    EXPECT_GT(total.triangles, 200u) << "seed " << seed;
    EXPECT_GT(total.unit, total.triangles / 10) << "seed " << seed;  // the shortcut is taken
  }
}

}  // namespace
}  // namespace tetdrill
