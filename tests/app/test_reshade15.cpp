// SPDX-License-Identifier: AGPL-3.0-or-later
// In-place shading of the cut (ChunkedSurface::invalidateSmooth): a new capsule that changes the
// capsule normal or the smooth position of a cached corner, but not the triangles around it,
// shades those cut triangles again in place instead of re-extracting their render cells. The
// scene must still equal a scene built from scratch from the same capsules bit for bit
// (positions, normals and winding) after every update, smooth and exact faces, for strokes that
// reverse, zig-zag over their own cavity, stop and restart, change radius and jump, one to three
// capsules per update; and it must equal the same run that re-extracts instead, while shading
// fewer triangles.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "../core/oracle_geometry.h"
#include "render_scenes.h"
#include "shown_triangles.h"

namespace tetdrill {
namespace {

using test::TriangleBits;

/// A stroke over cube12's top (z = 5) as a hand makes it, 0.3 mm capsules: along x, back over
/// its own groove, a zig-zag across it, a stop (the same sphere three times) and a restart with
/// a larger burr, a jump to a new spot, and a deeper pass.
std::vector<core::Capsule> handStroke() {
  std::vector<core::Capsule> out;
  core::Vec3 at{-3.0, -1.0, 5.2};
  double radius = 1.2;
  auto to = [&](const core::Vec3& p, int pieces) {
    for (int i = 1; i <= pieces; ++i) {
      const double s = static_cast<double>(i) / pieces;
      const core::Vec3 q{at[0] + s * (p[0] - at[0]), at[1] + s * (p[1] - at[1]),
                         at[2] + s * (p[2] - at[2])};
      out.push_back({i == 1 ? at : out.back().b, q, radius});
    }
    at = p;
  };
  to({1.0, -1.0, 5.0}, 12);  // along x
  to({-1.5, -0.8, 5.0}, 8);  // reverses over its own groove
  to({-0.5, 0.4, 4.9}, 4);   // zig-zag across it
  to({0.5, -1.6, 4.9}, 4);
  to({1.5, 0.4, 4.9}, 4);
  for (int i = 0; i < 3; ++i) out.push_back({at, at, radius});  // stops
  radius = 1.6;                                                 // restarts, larger burr
  to({2.5, 1.2, 4.8}, 5);
  at = {-2.5, 2.5, 5.3};  // jumps
  radius = 0.9;
  out.push_back({at, at, radius});
  to({-1.0, 3.0, 4.6}, 6);
  to({-1.0, 3.0, 4.0}, 3);  // deeper
  return out;
}

struct Run {
  std::size_t differentAfterUpdates = 0;  ///< triangles differing from scratch, all updates
  std::size_t triangles = 0;              ///< shown at the end
  render::SurfaceWorkCounts counts;
  std::vector<TriangleBits> bits;  ///< shown at the end
};

/// Drills `path` into an incremental scene (`perUpdate` capsules per update: 1, 2, 3, 1, 2, 3...
/// when 0), comparing it with a from-scratch scene after every update.
Run drill(const std::vector<core::Capsule>& path, bool smooth, bool reshade, int perUpdate) {
  core::HierarchicalMesh mesh = test::cube(5);
  render::BoneScene scene;
  scene.setSmoothCuts(smooth);
  scene.setSmoothReshadeInPlace(reshade);
  scene.setMesh(mesh, 2);
  test::PendingChanges pending;
  Run run;
  int pendingCount = 0, updates = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    test::erodeStep(mesh, path[i], pending, {&scene});
    const int want = perUpdate > 0 ? perUpdate : 1 + updates % 3;
    if (++pendingCount < want && i + 1 < path.size()) continue;
    test::updateScenes(mesh, pending, {&scene});
    pendingCount = 0;
    ++updates;
    std::size_t triangles = 0;
    run.differentAfterUpdates += test::differenceFromScratch(scene, mesh, triangles);
  }
  run.bits = test::sceneTriangleBits(scene);
  run.triangles = run.bits.size();
  run.counts = scene.workCounts();
  return run;
}

void expectInPlaceEqualsFromScratch(bool smooth) {
  const std::vector<core::Capsule> path = handStroke();
  for (const int perUpdate : {1, 0}) {
    SCOPED_TRACE(std::string(smooth ? "smooth" : "exact faces") + ", " +
                 (perUpdate == 1 ? "one capsule per update" : "1 to 3 capsules per update"));
    const Run inPlace = drill(path, smooth, true, perUpdate);
    EXPECT_EQ(inPlace.differentAfterUpdates, 0u);
    EXPECT_GT(inPlace.triangles, 2000u);
    // The path is taken: cut triangles shaded again in place, many of them.
    EXPECT_GT(inPlace.counts.reshadedInPlace, 500u);
    // The run that re-extracts those cells instead shows the same surface and shades more.
    const Run again = drill(path, smooth, false, perUpdate);
    EXPECT_EQ(again.differentAfterUpdates, 0u);
    EXPECT_EQ(again.counts.reshadedInPlace, 0u);
    EXPECT_TRUE(inPlace.bits == again.bits);
    EXPECT_LT(inPlace.counts.shadedTriangles, again.counts.shadedTriangles);
  }
}

TEST(Reshade15, SmoothCutShadedInPlaceEqualsFromScratch) { expectInPlaceEqualsFromScratch(true); }

TEST(Reshade15, ExactFacesShadedInPlaceEqualFromScratch) { expectInPlaceEqualsFromScratch(false); }

// Random strokes on a jittered mesh (spheres and capsules anywhere over its top, radii 0.4 to
// 1.6 mm, updates of one and of three capsules): the same, smooth and exact.
TEST(Reshade15, RandomStrokesOnAJitteredMeshEqualFromScratch) {
  core::ErosionParams params;
  params.dMax = 4;
  for (const bool smooth : {true, false}) {
    for (const std::uint32_t seed : {5u, 2027u}) {
      core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, seed),
                                  params);
      render::BoneScene scene;
      scene.setSmoothCuts(smooth);
      scene.setMesh(mesh, 2);
      test::PendingChanges pending;
      const std::vector<core::Capsule> path =
          oracle::randomCapsules(24, {0, 0, 5}, {12, 12, 8}, 0.4, 0.4, 1.6, 2.0, seed);
      std::size_t different = 0;
      for (std::size_t i = 0; i < path.size(); ++i) {
        test::erodeStep(mesh, path[i], pending, {&scene});
        if (i % 4 == 1 || i % 4 == 2) continue;  // updates of one and of three capsules
        test::updateScenes(mesh, pending, {&scene});
        std::size_t triangles = 0;
        different += test::differenceFromScratch(scene, mesh, triangles);
      }
      SCOPED_TRACE(std::string(smooth ? "smooth" : "exact") + ", seed " + std::to_string(seed));
      EXPECT_EQ(different, 0u);
      EXPECT_GT(scene.workCounts().reshadedInPlace, 0u);
    }
  }
}

// A mesh whose surface has cut faces before the scene knows any capsule (a carved CT mesh: the
// bone surface runs through the sub-tets; here a pocket eroded before the scene was set up and
// never recorded): their corners have no capsule normal yet. The first recorded capsules near
// them give them one, and every triangle using such a corner must show it, as a from-scratch
// scene does (the renderer used to miss these on the Philips CT mesh, exact faces most).
TEST(Reshade15, CutFacesShownBeforeTheFirstCapsuleTakeItsNormal) {
  for (const bool smooth : {true, false}) {
    for (const bool reshade : {true, false}) {
      SCOPED_TRACE(std::string(smooth ? "smooth" : "exact faces") +
                   (reshade ? ", in place" : ", re-extracted"));
      core::HierarchicalMesh mesh = test::cube(5);
      // The unrecorded pocket: a groove in the top face.
      for (int i = 0; i < 6; ++i) {
        const double x = -2.5 + 0.8 * i;
        static_cast<void>(mesh.erode({{x, 0.4, 5.1}, {x + 0.8, 0.4, 5.1}, 1.3}));
      }
      render::BoneScene scene;
      scene.setSmoothCuts(smooth);
      scene.setSmoothReshadeInPlace(reshade);
      scene.setMesh(mesh, 2);
      ASSERT_EQ(scene.erodedCapsuleCount(), 0u);
      // Recorded strokes beside it and across it, one capsule per update.
      test::PendingChanges pending;
      std::size_t different = 0, triangles = 0;
      const std::vector<core::Capsule> path = {{{-1.0, 2.4, 5.3}, {0.5, 2.3, 5.3}, 1.0},
                                               {{0.5, 2.3, 5.3}, {1.5, 1.2, 5.2}, 1.0},
                                               {{1.5, 1.2, 5.2}, {1.6, -0.6, 5.2}, 1.0},
                                               {{1.6, -0.6, 5.2}, {0.2, -1.9, 5.3}, 1.0}};
      for (const core::Capsule& c : path) {
        test::erodeStep(mesh, c, pending, {&scene});
        test::updateScenes(mesh, pending, {&scene});
        different += test::differenceFromScratch(scene, mesh, triangles);
      }
      EXPECT_GT(triangles, 2000u);
      EXPECT_EQ(different, 0u);
    }
  }
}

}  // namespace
}  // namespace tetdrill
