// SPDX-License-Identifier: AGPL-3.0-or-later
// The chunk assembly of an incremental BoneScene (issue 16, the shared update cost): a dirty
// chunk that outgrows its limit is split without being assembled whole first
// (ChunkedSurface::assembleOrSplit), and the roots' triangle arrays append in place
// (ChunkedSurface::Floats). After a stroke that makes one chunk split several times, with smooth
// cuts and with exact faces, the shown triangles (positions and normals, raw bits) equal a scene
// built from scratch from the same mesh and capsules, and every chunk shows what its roots hold.
// Label `render`.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "render_scenes.h"
#include "shown_triangles.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill {
namespace {

using TriBits = test::TriangleBits;

struct ChunkRun {
  std::vector<TriBits> shown, full;
  std::size_t chunksBefore = 0, chunksAfter = 0, rebuilt = 0, updates = 0, triangles = 0;
};

/// cube12 refined to depth 5 (as test_smooth_normals.cpp's stroke test), a scene whose roots
/// all start in one chunk, updated after every capsule of `path`, and a from-scratch scene.
ChunkRun runStroke(bool smooth, const std::vector<core::Capsule>& path,
                   std::size_t perChunk = 1000) {
  core::HierarchicalMesh mesh = test::cube(5);
  render::BoneScene scene;
  scene.setSmoothCuts(smooth);
  scene.setMesh(mesh, perChunk);  // 1000: one chunk of all 12 roots, which the stroke splits
  ChunkRun out;
  out.chunksBefore = scene.surfaceProps().size();
  test::PendingChanges pending;
  for (const core::Capsule& c : path) {
    test::erodeStep(mesh, c, pending, {&scene});
    if (pending.roots.empty()) continue;
    test::updateScenes(mesh, pending, {&scene});
    out.rebuilt += scene.lastUpdate().rebuiltChunks;
    ++out.updates;
  }
  out.chunksAfter = scene.surfaceProps().size();
  out.triangles = scene.triangleCount();
  out.shown = test::sceneTriangleBits(scene);
  render::BoneScene full;
  full.setSmoothCuts(smooth);
  for (const core::Capsule& c : scene.erodedCapsules()) full.addErodedCapsule(c);
  full.setMesh(mesh, 2);
  out.full = test::sceneTriangleBits(full);
  return out;
}

class Exact14Chunks : public ::testing::TestWithParam<bool> {};

TEST_P(Exact14Chunks, SplitChunksEqualFromScratch) {
  const ChunkRun run = runStroke(GetParam(), test::cube12GrooveStroke());
  EXPECT_EQ(run.chunksBefore, 1u);
  EXPECT_GE(run.chunksAfter, 3u) << "the stroke must split the chunk (twice at least)";
  // Each split rebuilds its two halves on top of the dirty chunks.
  EXPECT_GE(run.rebuilt, run.updates + 2 * (run.chunksAfter - 1));
  EXPECT_EQ(run.triangles, run.shown.size());
  ASSERT_GT(run.shown.size(), 1500u);
  EXPECT_EQ(run.shown.size(), run.full.size());
  EXPECT_TRUE(run.shown == run.full) << "the incremental scene differs from a from-scratch one";
}

INSTANTIATE_TEST_SUITE_P(SmoothAndExact, Exact14Chunks, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? "Smooth" : "ExactFaces";
                         });

}  // namespace
}  // namespace tetdrill
