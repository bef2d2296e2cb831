// SPDX-License-Identifier: AGPL-3.0-or-later
// The render bench's cube12 stroke (bench/bench_surface_update.cpp): a straight line along x
// through y = z = 0, 1.5 mm burr, 30 capsules of 0.4 r from x = 5 + r, the last 11 past the cube
// (they erode nothing). After its updates the incremental scene must equal a scene built from
// scratch from the same capsules bit for bit (positions and normals), smooth and exact faces,
// with one capsule per update and with two (a frame that falls behind).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <vector>

#include "render_scenes.h"
#include "shown_triangles.h"

namespace tetdrill {
namespace {

using test::differenceFromScratch;

/// How the stroke's capsules reach the scene.
enum class Steps {
  /// As DrillWorkspace::drill and the bench: a capsule that erodes nothing is not recorded.
  kChangedOnly,
  /// Every capsule recorded, and the update called even when the step changed no root.
  kAll,
};

/// Drills the bench stroke on cube12 into an incremental scene, one update per `perUpdate`
/// capsules (and one after the last), and returns its differences from a from-scratch scene
/// after each update, summed.
std::size_t strokeDifference(bool smooth, int perUpdate, Steps steps, std::size_t& triangles) {
  core::HierarchicalMesh mesh = test::cube();
  render::BoneScene scene;
  scene.setSmoothCuts(smooth);
  scene.setMesh(mesh, 2);
  const double r = 1.5;
  core::Vec3 prev{5.0 + r, 0.0, 0.0};
  test::PendingChanges pending;
  std::size_t different = 0;
  for (int i = 1; i <= 30; ++i) {
    const core::Vec3 c{5.0 + r - 0.4 * r * i, 0.0, 0.0};
    const core::Capsule cap{prev, c, r};
    prev = c;
    if (steps == Steps::kAll) {
      test::erodeStep(mesh, cap, pending, {&scene});
    } else {
      const core::StepResult res = mesh.erode(cap);
      if (!res.changedRoots.empty()) {
        scene.addErodedCapsule(cap);
        pending.roots.insert(pending.roots.end(), res.changedRoots.begin(), res.changedRoots.end());
        pending.cells.insert(pending.cells.end(), res.changedCells.begin(), res.changedCells.end());
      }
    }
    if (i % perUpdate != 0 && i != 30) continue;
    test::updateScenes(mesh, pending, {&scene});
    different += differenceFromScratch(scene, mesh, triangles);  // after every update
  }
  return different;
}

void expectStrokeEqualsFromScratch(bool smooth) {
  for (const Steps steps : {Steps::kChangedOnly, Steps::kAll}) {
    for (const int perUpdate : {1, 2}) {
      std::size_t triangles = 0;
      EXPECT_EQ(strokeDifference(smooth, perUpdate, steps, triangles), 0u)
          << perUpdate << " capsule(s) per update, "
          << (steps == Steps::kAll ? "every capsule" : "eroding capsules only");
      EXPECT_GT(triangles, 5000u);
    }
  }
}

TEST(Inc14StraightStroke, SmoothEqualsFromScratch) { expectStrokeEqualsFromScratch(true); }

TEST(Inc14StraightStroke, ExactFacesEqualFromScratch) { expectStrokeEqualsFromScratch(false); }

// A capsule past the cube erodes nothing, yet it shades the cut near it (capsule normals, and
// the smooth corners): recorded without an update the scene differs from a from-scratch one (what
// a comparison that skips the updates of empty steps sees), and an update with no changed roots
// brings it up to date.
TEST(Inc14StraightStroke, CapsuleThatErodesNothingShowsAtTheNextUpdate) {
  for (const bool smooth : {true, false}) {
    core::HierarchicalMesh mesh = test::cube();
    render::BoneScene scene;
    scene.setSmoothCuts(smooth);
    scene.setMesh(mesh, 2);
    const double r = 1.5;
    test::PendingChanges pending;
    core::Vec3 prev{5.0 + r, 0.0, 0.0};
    for (int i = 1; i <= 19; ++i) {  // through the cube: every step erodes
      const core::Vec3 c{5.0 + r - 0.4 * r * i, 0.0, 0.0};
      test::erodeStep(mesh, core::Capsule{prev, c, r}, pending, {&scene});
      prev = c;
      ASSERT_FALSE(pending.roots.empty()) << i;
      test::updateScenes(mesh, pending, {&scene});
    }
    std::size_t triangles = 0;
    ASSERT_EQ(differenceFromScratch(scene, mesh, triangles), 0u) << smooth;
    const core::Vec3 c{5.0 + r - 0.4 * r * 20, 0.0, 0.0};
    test::erodeStep(mesh, core::Capsule{prev, c, r}, pending, {&scene});
    EXPECT_TRUE(pending.roots.empty());
    EXPECT_GT(differenceFromScratch(scene, mesh, triangles), 0u) << smooth;  // not shown yet
    test::updateScenes(mesh, pending, {&scene});
    EXPECT_EQ(differenceFromScratch(scene, mesh, triangles), 0u) << smooth;
  }
}

}  // namespace
}  // namespace tetdrill
