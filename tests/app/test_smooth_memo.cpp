// SPDX-License-Identifier: AGPL-3.0-or-later
// The corner memos of the smooth cut (issue 16, SurfaceShading::CornerMemo): the smooth-corner
// cache of each root also keeps the capsule normal of the corner (brought up to date with the
// capsules added since, not computed again) and whether the rim set has seen it. A scene with
// them must show what a scene without them shows, positions and normals bit for bit, after every
// update (and both equal a from-scratch scene's, test_smooth_normals.cpp). Label `render`.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "../core/oracle_geometry.h"
#include "render_scenes.h"
#include "shown_triangles.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill {
namespace {

/// The raw bits of every shown triangle (positions and normals), sorted: the scene with memos
/// shades some triangles again in place where the one without re-extracts their cells, so the
/// order of triangles within a chunk differs.
std::vector<test::TriangleBits> shownBits(const render::BoneScene& scene) {
  return test::sceneTriangleBits(scene);
}

/// Applies `path` to two scenes of `mesh` (with and without memos), `perUpdate` capsules per
/// update; returns the number of updates after which they differed.
int updatesThatDiffer(core::HierarchicalMesh mesh, const std::vector<core::Capsule>& path,
                      std::size_t perUpdate, int& updates) {
  render::BoneScene memo, plain;
  plain.setSmoothCornerMemos(false);
  memo.setMesh(mesh, 2);
  plain.setMesh(mesh, 2);
  int differ = 0;
  updates = 0;
  test::PendingChanges pending;
  for (std::size_t i = 0; i < path.size(); ++i) {
    test::erodeStep(mesh, path[i], pending, {&memo, &plain});
    if ((i + 1) % perUpdate != 0 && i + 1 != path.size()) continue;
    test::updateScenes(mesh, pending, {&memo, &plain});
    ++updates;
    if (shownBits(memo) != shownBits(plain)) ++differ;
  }
  return differ;
}

TEST(SmoothCornerMemo, ShowsTheSameSurfaceAsShadingWithoutMemos) {
  for (const std::uint32_t seed : {5u, 31u, 977u}) {
    core::ErosionParams params;
    params.dMax = 4;
    core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, seed),
                                params);
    const std::vector<core::Capsule> path =
        oracle::randomCapsules(18, {0, 0, 5}, {12, 12, 8}, 0.5, 0.4, 1.8, 2.5, seed);
    for (const std::size_t perUpdate : {std::size_t{1}, std::size_t{3}}) {
      int updates = 0;
      EXPECT_EQ(updatesThatDiffer(mesh, path, perUpdate, updates), 0)
          << "seed " << seed << ", " << perUpdate << " capsules per update";
      EXPECT_GT(updates, 5);
    }
  }
}

// A stroke in short steps into cube12 at d_max 5 (as the mouse makes it): most re-shaded corners
// have a memo whose normal the later capsules of the stroke bring up to date.
TEST(SmoothCornerMemo, StrokeAcrossCube12MatchesShadingWithoutMemos) {
  const std::vector<core::Capsule> path = test::cube12GrooveStroke();
  int updates = 0;
  EXPECT_EQ(updatesThatDiffer(test::cube(5), path, 1, updates), 0);
  EXPECT_EQ(updates, static_cast<int>(path.size()));
}

}  // namespace
}  // namespace tetdrill
