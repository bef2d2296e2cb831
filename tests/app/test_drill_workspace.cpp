// SPDX-License-Identifier: AGPL-3.0-or-later
// DrillWorkspace's reset on a carved bone (issue 11): back to the carved state, not to the roots
// the CT was carved from; a carved bone keeps its d_max; one opened drilled cannot be reset. The
// uncarved control resets to its roots' volume.
#include <gtest/gtest.h>

#include <vector>

#include "tetdrill/core/carve.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/drill_workspace.h"

namespace tetdrill {
namespace {

/// cube12 (side 10 mm, centred on 0) carved to its lower half: material where z <= 0.
core::HierarchicalMesh carvedCube() {
  core::TetMesh cube = core::makeCube12();
  core::validateAndOrient(cube, "cube12");
  core::ErosionParams p;
  p.dMax = 4;
  core::HierarchicalMesh hm(std::move(cube), p);
  core::FieldGrid g;
  g.size = {13, 13, 13};
  g.origin = {-6.0, -6.0, -6.0};
  std::vector<float> v(13 * 13 * 13);
  for (std::size_t k = 0; k < 13; ++k)
    for (std::size_t i = 0; i < 13 * 13; ++i) v[k * 169 + i] = -(-6.0f + static_cast<float>(k));
  core::CarveParams cp;
  cp.maxDepth = 3;
  cp.rule = core::CarveRule::kTrilinear;
  hm.carve(core::CarveField(g, v), cp);
  return hm;
}

core::Capsule burrAt(double x, double y, double z) { return {{x, y, z}, {x, y, z}, 1.5}; }

TEST(DrillWorkspace, ResetOfACarvedBoneGoesBackToTheCarveNotToTheRoots) {
  const core::HierarchicalMesh carved = carvedCube();
  const double carvedVolume = carved.remainingVolumeMm3();
  ASSERT_NEAR(carvedVolume, 500.0, 15.0);  // half the cube, up to the straddling leaves
  render::BoneScene scene;
  render::DrillWorkspace ws(carved, scene, 4);
  ws.beginStroke();
  ws.drill(burrAt(0.0, 0.0, 0.0));
  EXPECT_GT(ws.removedVolumeMm3(), 1.0);
  ws.reset();
  EXPECT_DOUBLE_EQ(ws.mesh().remainingVolumeMm3(), carvedVolume);
  EXPECT_DOUBLE_EQ(ws.removedVolumeMm3(), 0.0);
  EXPECT_EQ(ws.mesh().stats().nodes, carved.stats().nodes);
  core::ErosionParams deeper = ws.mesh().params();
  deeper.dMax = 5;
  EXPECT_THROW(ws.reset(deeper), InputError);
  EXPECT_DOUBLE_EQ(ws.mesh().remainingVolumeMm3(), carvedVolume);
}

TEST(DrillWorkspace, ACarvedBoneOpenedDrilledCannotBeReset) {
  core::HierarchicalMesh drilled = carvedCube();
  drilled.erode(burrAt(0.0, 0.0, 0.0));
  render::BoneScene scene;
  render::DrillWorkspace ws(drilled, scene, 4);
  EXPECT_THROW(ws.reset(), InputError);
}

TEST(DrillWorkspace, AnUncarvedMeshResetsToItsRoots) {
  core::TetMesh cube = core::makeCube12();
  core::validateAndOrient(cube, "cube12");
  render::BoneScene scene;
  render::DrillWorkspace ws(core::HierarchicalMesh(std::move(cube), {}), scene, 4);
  ws.drill(burrAt(5.0, 5.0, 5.0));
  EXPECT_GT(ws.removedVolumeMm3(), 1.0);
  ws.reset();
  EXPECT_NEAR(ws.mesh().remainingVolumeMm3(), 1000.0, 1e-9);
}

}  // namespace
}  // namespace tetdrill
