// SPDX-License-Identifier: AGPL-3.0-or-later
// BoneScene::workCounts (issue 16, tetdrill-render-bench): what the smooth cut's update does on
// top of the exact faces, counted. The counts follow the code paths they name: every shaded
// triangle looks up its 3 corners, a projection is a miss or an in-place projection, the exact
// faces look up only their cut corners' normal memos, and the smooth cut shades at least the exact
// faces' triangles (the invalidation only adds cells). Label `render`.
#include <gtest/gtest.h>

#include <vector>

#include "../core/oracle_geometry.h"
#include "render_scenes.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill {
namespace {

struct StrokeRun {
  render::SurfaceWorkCounts afterSetMesh, atEnd;
  std::size_t triangles = 0;
};

StrokeRun strokes(bool smooth) {
  core::ErosionParams params;
  params.dMax = 4;
  core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, 31),
                              params);
  render::BoneScene scene;
  scene.setSmoothCuts(smooth);
  scene.setMesh(mesh, 2);
  StrokeRun run;
  run.afterSetMesh = scene.workCounts();
  run.triangles = scene.triangleCount();
  test::PendingChanges pending;
  for (const core::Capsule& c :
       oracle::randomCapsules(12, {0, 0, 5}, {12, 12, 8}, 0.5, 0.4, 1.8, 2.5, 31)) {
    test::erodeStep(mesh, c, pending, {&scene});
    test::updateScenes(mesh, pending, {&scene});
  }
  run.atEnd = scene.workCounts();
  return run;
}

TEST(SmoothWorkCounts, FollowTheirCodePaths) {
  const StrokeRun exact = strokes(false);
  const StrokeRun smooth = strokes(true);
  // setMesh shades every shown triangle once.
  EXPECT_EQ(exact.afterSetMesh.shadedTriangles, exact.triangles);
  EXPECT_EQ(smooth.afterSetMesh.shadedTriangles, smooth.triangles);
  EXPECT_EQ(exact.atEnd.cornerLookups, 0U);
  EXPECT_EQ(exact.atEnd.projections, 0U);
  // The exact faces look up only their cut faces' corners (their capsule normals' memos), at
  // most 3 per shaded triangle; the smooth cut keeps no such separate record.
  EXPECT_GT(exact.atEnd.exactCornerLookups, 0U);
  EXPECT_LE(exact.atEnd.exactCornerLookups, 3 * exact.atEnd.shadedTriangles);
  EXPECT_EQ(smooth.atEnd.exactCornerLookups, 0U);
  // Each shaded triangle of the smooth cut looks up its 3 corners.
  EXPECT_EQ(smooth.atEnd.cornerLookups, 3 * smooth.atEnd.shadedTriangles);
  // A projection is a miss of a look-up or a cached corner projected again in place.
  EXPECT_GE(smooth.atEnd.projections, smooth.atEnd.projectedInPlace);
  EXPECT_LE(smooth.atEnd.projections - smooth.atEnd.projectedInPlace, smooth.atEnd.cornerLookups);
  EXPECT_LE(smooth.atEnd.movedInPlace, smooth.atEnd.projectedInPlace);
  // The strokes cut into cached corners and move some of them.
  EXPECT_GT(smooth.atEnd.droppedInside, 0U);
  EXPECT_GT(smooth.atEnd.projectedInPlace, 0U);
  // The same strokes: the smooth cut re-extracts the erosion's cells and those it invalidates.
  EXPECT_GT(smooth.atEnd.shadedTriangles, exact.atEnd.shadedTriangles);
}

}  // namespace
}  // namespace tetdrill
