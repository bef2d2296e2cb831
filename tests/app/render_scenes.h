// SPDX-License-Identifier: AGPL-3.0-or-later
// The scenes the rendering tests draw: the paper's cube before and after a known stroke, and the
// drilling step (erode, record the capsule, update the scenes) their incremental scenes take.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill::test {

inline core::HierarchicalMesh cube() {
  core::TetMesh m = core::makeCube12();
  core::validateAndOrient(m, "cube12");
  return core::HierarchicalMesh(std::move(m));
}
/// The same cube (10 mm) refined down to `dMax`.
inline core::HierarchicalMesh cube(int dMax) {
  core::ErosionParams params;
  params.dMax = dMax;
  core::TetMesh m = core::makeCube12();
  core::validateAndOrient(m, "cube12");
  return core::HierarchicalMesh(std::move(m), params);
}

/// The roots and render cells that the steps since the scenes' last update changed, as
/// BoneScene::updateRoots takes them (one update may carry several steps, as a GUI frame does
/// when drawing falls behind the erosion).
struct PendingChanges {
  std::vector<std::uint32_t> roots;
  std::vector<std::uint64_t> cells;
};

/// One drilling step: erodes `c` on `mesh`, adds it to each scene's capsules (before the update
/// that shows its cut) and keeps what it changed in `pending` for updateScenes().
inline core::StepResult erodeStep(core::HierarchicalMesh& mesh, const core::Capsule& c,
                                  PendingChanges& pending,
                                  const std::vector<render::BoneScene*>& scenes) {
  const core::StepResult r = mesh.erode(c);
  pending.roots.insert(pending.roots.end(), r.changedRoots.begin(), r.changedRoots.end());
  pending.cells.insert(pending.cells.end(), r.changedCells.begin(), r.changedCells.end());
  for (render::BoneScene* scene : scenes) scene->addErodedCapsule(c);
  return r;
}

/// Updates each scene with the pending changes, then forgets them.
inline void updateScenes(const core::HierarchicalMesh& mesh, PendingChanges& pending,
                         const std::vector<render::BoneScene*>& scenes) {
  for (render::BoneScene* scene : scenes) scene->updateRoots(mesh, pending.roots, pending.cells);
  pending.roots.clear();
  pending.cells.clear();
}

/// `full` built from scratch from `scene`'s capsules on `mesh` (cells of `cellDepth`), in
/// `scene`'s mode: what the incremental `scene` must equal after its updates.
inline void buildFromScratch(render::BoneScene& full, const render::BoneScene& scene,
                             const core::HierarchicalMesh& mesh, int cellDepth) {
  full.setSmoothCuts(scene.smoothCuts());
  for (const core::Capsule& c : scene.erodedCapsules()) full.addErodedCapsule(c);
  full.setMesh(mesh, cellDepth);
}

/// The known stroke: across the top face (z = 5) into the front-left corner region seen by the
/// iso camera, 2 mm burr, in short capsules as the GUI produces them. Returns the changed roots
/// of its steps (the caller updates the scenes).
inline std::vector<std::uint32_t> knownStroke(core::HierarchicalMesh& mesh,
                                              std::vector<render::BoneScene*> scenes = {}) {
  PendingChanges pending;
  const core::Vec3 a{-3.0, -3.0, 5.0};
  const core::Vec3 b{3.5, 1.0, 4.0};
  constexpr int kSteps = 8;
  for (int i = 0; i < kSteps; ++i) {
    core::Capsule c;
    for (int k = 0; k < 3; ++k) {
      c.a[k] = a[k] + (b[k] - a[k]) * i / kSteps;
      c.b[k] = a[k] + (b[k] - a[k]) * (i + 1) / kSteps;
    }
    c.radius = 2.0;
    erodeStep(mesh, c, pending, scenes);
  }
  return pending.roots;
}

/// A groove in short steps across cube12's top (1.5 mm burr, 14 capsules, as the mouse makes
/// it), for the smooth-cut tests that compare an incremental scene with another.
inline std::vector<core::Capsule> cube12GrooveStroke() {
  std::vector<core::Capsule> path;
  const core::Vec3 a{-4.0, -2.5, 5.2}, b{3.0, 2.0, 3.5};
  constexpr int kSteps = 14;
  for (int i = 0; i < kSteps; ++i) {
    core::Capsule c;
    for (int k = 0; k < 3; ++k) {
      c.a[k] = a[k] + (b[k] - a[k]) * i / kSteps;
      c.b[k] = a[k] + (b[k] - a[k]) * (i + 1) / kSteps;
    }
    c.radius = 1.5;
    path.push_back(c);
  }
  return path;
}

}  // namespace tetdrill::test
