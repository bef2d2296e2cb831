// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-render-bench --device: the render-cell surface update of a device session (issue 10
// part 4). A scripted device plunges the spinning burr into the mesh from its +x side at mid
// height and depth; the haptics Simulator runs its loops deterministically (virtual clock, 1 kHz
// haptics, 250 Hz collision); every collision step extracts its changed render cells once and
// queues them with its exact capsule (haptics::StepSurface), and the scene takes each step's
// entry right away as the GUI does (BoneScene::updateCellsFrom: no mesh access, no re-extraction
// beyond the cells the collision thread sent). Times that update per step, wall and thread CPU.
#include <bit>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "bench_surface_checksum.h"
#include "bench_surface_device.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/step_surface_scene.h"

namespace tetdrill::bench {

namespace {

double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double wallMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::string scratchField(bool on, std::size_t differences, std::size_t scratchTriangles) {
  if (!on) return {};
  return ", \"scratch_differences\": " + std::to_string(differences) +
         ", \"scratch_triangles\": " + std::to_string(scratchTriangles);
}

std::string checksumField(bool on, std::uint64_t sum) {
  if (!on) return {};
  char buf[64];
  std::snprintf(buf, sizeof buf, ", \"surface_checksum\": \"%016llx\"",
                static_cast<unsigned long long>(sum));
  return buf;
}

int runDeviceBench(const std::string& input, core::HierarchicalMesh mesh, double radiusMm,
                   double plungeMm, double plungeS, std::size_t rootsPerChunk, bool exactFaces,
                   int frameSteps, bool checksum, bool scratchDiff) {
  render::BoneScene scene;
  scene.setSmoothCuts(!exactFaces);
  const double t0 = wallMs();
  scene.setMesh(mesh, rootsPerChunk);
  const double setMs = wallMs() - t0;
  const auto b = scene.bounds();
  const double y = 0.5 * (b[2] + b[3]);
  const double z = 0.5 * (b[4] + b[5]);
  // The plunge: from just outside the +x side, plungeMm deep along -x in plungeS, then held for
  // a tenth of that; the spin button is held throughout.
  haptics::DeviceSample a;
  a.position = {b[1] + radiusMm + 0.5, y, z};
  a.axis = {1.0, 0.0, 0.0};
  haptics::DeviceSample c = a;
  c.t = plungeS;
  c.position[0] -= plungeMm;
  haptics::DeviceSample d = c;
  d.t = plungeS * 1.1;
  haptics::ScriptedDevice device({a, c, d}, 3.0, "scripted plunge");
  haptics::SimulatorConfig cfg;
  cfg.hapticHz = 1000.0;
  cfg.collisionHz = 250.0;
  cfg.tool.burrRadiusMm = radiusMm;
  cfg.haptic.forceLimitN = 3.0;
  cfg.pullStepSurfaces = true;
  cfg.moreRenderCells = scene.rootsNearCopy();
  std::vector<double> update, updateCpu, triangles, cells, projections;
  haptics::Simulator* sim = nullptr;
  std::uint64_t entries = 0;
  // Deterministic run: the collision step's hook is on this thread, just after the step queued
  // its surface. Every frameSteps steps (8: a 30 Hz GUI frame at 250 Hz) the queued entries are
  // taken, merged and applied as DeviceDrill's timer does.
  std::size_t stepNo = 0;
  cfg.onCollisionStep = [&](const haptics::CollisionStepInfo&) {
    if (++stepNo % static_cast<std::size_t>(frameSteps) != 0) return;
    std::vector<std::unique_ptr<haptics::StepSurface>> batch;
    std::unique_ptr<haptics::StepSurface> one;
    while (sim->popStepSurface(one)) batch.push_back(std::move(one));
    if (batch.empty()) return;
    entries += batch.size();
    const double w0 = wallMs(), c0 = cpuMs();
    const haptics::StepSurface s = haptics::mergeStepSurfaces(batch);
    std::size_t nCells = 0;
    for (const haptics::StepSurface::Root& r : s.roots) {
      nCells += static_cast<std::size_t>(std::popcount(r.cells));
    }
    const std::size_t p0 = scene.smoothProjections();
    render::showStepSurface(scene, s);
    update.push_back(wallMs() - w0);
    projections.push_back(static_cast<double>(scene.smoothProjections() - p0));
    updateCpu.push_back(cpuMs() - c0);
    triangles.push_back(static_cast<double>(s.triangles.size()));
    cells.push_back(static_cast<double>(nCells));
  };
  const double volumeBefore = mesh.remainingVolumeMm3();
  haptics::Simulator simulator(std::move(mesh), device, cfg);
  sim = &simulator;
  const double r0 = wallMs(), rc0 = cpuMs();
  const haptics::SimulationStats st = simulator.runDeterministic();
  const double runWall = wallMs() - r0, runCpu = cpuMs() - rc0;
  // The run is over: the steps after the last frame (up to frameSteps - 1 of them, still eroding
  // when the plunge ends held in the bone) and whatever the end's flush queued are still in the
  // queue. DeviceDrill::finish() shows them, and so does the bench, untimed (it is not a frame),
  // before the surface is fingerprinted or compared with a from-scratch scene.
  const std::uint64_t entriesAtEnd = render::showStepSurfacesAfterRun(scene, simulator);
  const ScratchDiff sd = scratchDiff ? scratchDifferences(scene, simulator.mesh()) : ScratchDiff{};
  using core::percentile;
  std::printf(
      "{\"input\": \"%s\", \"mode\": \"device\", \"burr_radius_mm\": %.2f, \"plunge_mm\": %.1f, "
      "\"plunge_s\": %.2f, \"frame_steps\": %d, \"updates\": %zu, \"collision_steps\": %llu, "
      "\"surface_entries\": %llu, \"entries_at_end\": %llu, "
      "\"surfaces_dropped\": %llu, \"chunks\": %zu, \"smooth_cuts\": %s, \"set_mesh_ms\": %.1f, "
      "\"triangles\": %zu, \"step_triangles_p50\": %.0f, \"step_cells_p50\": %.0f, "
      "\"surface_update_ms_p50\": %.3f, \"surface_update_ms_p95\": %.3f, "
      "\"surface_update_cpu_ms_p50\": %.3f, \"surface_update_cpu_ms_p95\": %.3f, "
      "\"smooth_projections_p50\": %.0f, \"stale_smooth_cells\": %zu, "
      "\"run_wall_s\": %.2f, \"run_cpu_s\": %.2f, \"removed_mm3\": %.2f%s%s}\n",
      input.c_str(), radiusMm, plungeMm, plungeS, frameSteps, update.size(),
      static_cast<unsigned long long>(st.collisionSteps), static_cast<unsigned long long>(entries),
      static_cast<unsigned long long>(entriesAtEnd),
      static_cast<unsigned long long>(st.surfacesDropped), scene.surfaceProps().size(),
      exactFaces ? "false" : "true", setMs, scene.triangleCount(), percentile(triangles, 0.5),
      percentile(cells, 0.5), percentile(update, 0.5), percentile(update, 0.95),
      percentile(updateCpu, 0.5), percentile(updateCpu, 0.95), percentile(projections, 0.5),
      scene.staleSmoothCells(), runWall / 1e3, runCpu / 1e3,
      volumeBefore - simulator.mesh().remainingVolumeMm3(),
      checksumField(checksum, checksum ? surfaceChecksum(scene) : 0).c_str(),
      scratchField(scratchDiff, sd.differences, sd.triangles).c_str());
  return 0;
}

}  // namespace tetdrill::bench
