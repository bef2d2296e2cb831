// SPDX-License-Identifier: AGPL-3.0-or-later
// A device session's step surfaces shown in a BoneScene: the one place that turns the collision
// thread's merged StepSurface into BoneScene::updateCellsFrom entries (GUI, render bench, tests).
// Header-only: the render library itself does not link the haptics module; its users do.
#pragma once

#include <span>
#include <vector>

#include "tetdrill/haptics/simulator.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill::render {

/// Shows one merged step surface: its exact capsules first (they shade the cut and move the
/// smooth corners), then its cells, each replaced by the triangles the collision thread extracted.
inline SurfaceUpdateInfo showStepSurface(BoneScene& scene, const haptics::StepSurface& s) {
  for (const core::Capsule& c : s.capsules) scene.addErodedCapsule(c);
  std::vector<BoneScene::RootCells> changes;
  changes.reserve(s.roots.size());
  for (const haptics::StepSurface::Root& r : s.roots) {
    changes.push_back(
        {r.root, r.cells,
         std::span<const core::VisibleTriangle>(s.triangles).subspan(r.first, r.count), r.changed});
  }
  return scene.updateCellsFrom(changes);
}

}  // namespace tetdrill::render
