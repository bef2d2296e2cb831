// SPDX-License-Identifier: AGPL-3.0-or-later
// A device session's step surfaces shown in a BoneScene: the one place that turns the collision
// thread's merged StepSurface into BoneScene::updateCellsFrom entries (GUI, render bench, tests).
// Header-only: the render library itself does not link the haptics module; its users do.
#pragma once

#include <cstddef>
#include <memory>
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

/// Shows every step surface queued in `sim` (SimulatorConfig::pullStepSurfaces) as one merged
/// entry (each cell shaded once, with the newest triangles: a GUI frame's batch); returns how
/// many entries it took (0: none waiting, nothing shown).
inline std::size_t showQueuedStepSurfaces(BoneScene& scene, haptics::Simulator& sim) {
  std::vector<std::unique_ptr<haptics::StepSurface>> batch;
  std::unique_ptr<haptics::StepSurface> one;
  while (sim.popStepSurface(one)) batch.push_back(std::move(one));
  if (!batch.empty()) showStepSurface(scene, haptics::mergeStepSurfaces(batch));
  return batch.size();
}

/// The end of a device session, after run() returned: the steps after the last frame are still
/// queued (a session that ends cutting leaves up to a frame's worth), and entries dropped near
/// the end are still owed. Shows the queue, then, while cells are owed (at most 4 rounds), queues
/// them (the run is over: this thread may act as the writer) and shows them. Returns the entries
/// shown. DeviceDrill::finish(), the render bench and the tests' device sessions end with it.
inline std::size_t showStepSurfacesAfterRun(BoneScene& scene, haptics::Simulator& sim) {
  std::size_t shown = showQueuedStepSurfaces(scene, sim);
  for (int i = 0; i < 4 && sim.surfaceRootsOwed() > 0; ++i) {
    sim.flushOwedSurfaces();
    shown += showQueuedStepSurfaces(scene, sim);
  }
  return shown;
}

}  // namespace tetdrill::render
