// SPDX-License-Identifier: AGPL-3.0-or-later
// The scripted device session the rendering tests replay: a 1.5 mm burr plunging into cube12
// (d_max 5), sliding at depth and going back up, through the haptics Simulator with its step
// surfaces pulled (1 kHz haptic loop, 200 Hz collision steps) and shown on a BoneScene every
// `frameSteps` collision steps as DeviceDrill does (BoneScene::updateCellsFrom, the mesh never
// read by the scene).
#pragma once
#include <cstddef>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/step_surface_scene.h"

namespace tetdrill::test {

/// How runCube12DeviceSession ends.
struct Cube12SessionEnd {
  /// The script's last stretch stays in the bone, 1 mm deeper at the end (its last steps still
  /// erode, as the render bench's plunge does), instead of going back up above the cube.
  bool inBone = false;
  /// When the run has returned, show what is still queued and what dropped entries still owe, as
  /// DeviceDrill::finish() does. Off only to show that this matters.
  bool show = true;
};

/// Runs the session on `scene` (configured by the caller, e.g. setSmoothCuts; its mesh is set
/// here), with a step-surface queue of `capacity` entries (small: entries are dropped and owed).
/// `atEnd` sees the simulator's final mesh (for a from-scratch scene); returns the run's stats.
/// `entriesAtEnd` (may be null): the entries still queued when the run returned, counting
/// those that the owed cells' flushes queued.
inline haptics::SimulationStats runCube12DeviceSession(
    render::BoneScene& scene, int frameSteps, std::size_t capacity,
    const std::function<void(const core::HierarchicalMesh&)>& atEnd, Cube12SessionEnd end = {},
    std::size_t* entriesAtEnd = nullptr) {
  core::ErosionParams params;
  params.dMax = 5;
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  core::HierarchicalMesh mesh(std::move(m), params);
  scene.setMesh(mesh, 2);
  std::vector<haptics::DeviceSample> rows(5);
  rows[0].position = {0.3, -0.2, 8.0};
  rows[1].t = 0.5;
  rows[1].position = {0.3, -0.2, 3.5};
  rows[2].t = 1.0;
  rows[2].position = {2.5, 1.0, 3.0};
  rows[3].t = 1.3;
  rows[3].position = {2.0, -1.5, 4.0};
  rows[4].t = 1.5;
  rows[4].position = end.inBone ? core::Vec3{2.0, -1.5, 3.0} : core::Vec3{2.0, -1.5, 8.0};
  haptics::ScriptedDevice device(rows);
  haptics::SimulatorConfig cfg;
  cfg.hapticHz = 1000;
  cfg.collisionHz = 200;
  cfg.tool.burrRadiusMm = 1.5;
  cfg.tool.shaftLengthMm = 10.0;
  cfg.haptic.forceLimitN = 3.0;
  cfg.pullStepSurfaces = true;
  cfg.stepSurfaceQueueCapacity = capacity;
  cfg.moreRenderCells = scene.rootsNearCopy();
  haptics::Simulator* sim = nullptr;
  std::size_t steps = 0;
  cfg.onCollisionStep = [&](const haptics::CollisionStepInfo&) {
    if (++steps % static_cast<std::size_t>(frameSteps) == 0) {
      render::showQueuedStepSurfaces(scene, *sim);
    }
  };
  haptics::Simulator simulator(std::move(mesh), device, cfg);
  sim = &simulator;
  const haptics::SimulationStats st = simulator.runDeterministic();
  // DeviceDrill::finish(): the steps after the last frame, then what is still owed (or, left
  // out, only taken from the queue).
  std::size_t left = 0;
  if (end.show) {
    left = render::showStepSurfacesAfterRun(scene, simulator);
  } else {
    for (std::unique_ptr<haptics::StepSurface> one; simulator.popStepSurface(one);) ++left;
  }
  if (entriesAtEnd != nullptr) *entriesAtEnd = left;
  atEnd(simulator.mesh());
  return st;
}

}  // namespace tetdrill::test
