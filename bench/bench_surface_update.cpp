// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-render-bench MESH.vtu|cube12 [RADIUS_MM] [STEPS] [ROOTS_PER_CHUNK]: surface update time
// per erosion step, without rendering. A straight stroke enters the mesh from its +x side at mid
// height and depth in steps of 0.4 radius (as mouse drilling does). Prints one JSON line; never
// fails on timing.
// tetdrill-render-bench --device MESH [RADIUS_MM] [--plunge-mm MM] [--plunge-s S]
// [--frame-steps N]: a device
// session's render-cell surface update instead (bench_surface_device.cpp).
// --checksum (either mode): also prints a fingerprint of the shown surface (positions and
// normals, bit for bit; bench_surface_checksum.h), after every update (folded) for the stroke and
// at the end for a device session, to compare two builds.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "bench_surface_checksum.h"
#include "bench_surface_device.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/session.h"

int main(int argc, char** argv) {
  using namespace tetdrill;
  // --exact-faces (anywhere): the exact sub-tet faces, not the smooth cut (issue 16).
  bool exactFaces = false;
  bool deviceMode = false;
  bool checksum = false;
  // --no-reshade: re-extract the cells of corners whose normal or position changed (the update
  // before in-place shading; the same surface), for a comparison in one build.
  bool reshade = true;
  // --scratch-diff: the final surface's difference from a from-scratch scene (JSON
  // scratch_differences; bench_surface_checksum.h).
  bool scratchDiff = false;
  double plungeMm = 12.0, plungeS = 2.0;
  int frameSteps = 8;
  int n = 0;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--exact-faces") {
      exactFaces = true;
    } else if (std::string(argv[i]) == "--checksum") {
      checksum = true;
    } else if (std::string(argv[i]) == "--scratch-diff") {
      scratchDiff = true;
    } else if (std::string(argv[i]) == "--no-reshade") {
      reshade = false;
    } else if (std::string(argv[i]) == "--device") {
      deviceMode = true;
    } else if (std::string(argv[i]) == "--plunge-mm" && i + 1 < argc) {
      plungeMm = std::atof(argv[++i]);
    } else if (std::string(argv[i]) == "--plunge-s" && i + 1 < argc) {
      plungeS = std::atof(argv[++i]);
    } else if (std::string(argv[i]) == "--frame-steps" && i + 1 < argc) {
      frameSteps = std::atoi(argv[++i]);
    } else {
      argv[n++] = argv[i];
    }
  }
  argc = n;
  if (argc < 2) {
    std::cerr << "usage: tetdrill-render-bench MESH.vtu|cube12 [RADIUS_MM] [STEPS] "
                 "[ROOTS_PER_CHUNK] [--exact-faces] [--checksum] [--no-reshade] [--scratch-diff] "
                 "[--device "
                 "[--plunge-mm MM] "
                 "[--plunge-s S] "
                 "[--frame-steps N]]\n";
    return 2;
  }
  try {
    const double r = argc > 2 ? std::atof(argv[2]) : 2.0;
    const int steps = argc > 3 ? std::atoi(argv[3]) : 80;
    const std::size_t chunk = argc > 4 ? static_cast<std::size_t>(std::atoi(argv[4])) : 0;
    render::SceneInput in = render::loadSceneInput(argv[1]);
    if (!in.mesh) throw InputError(std::string(argv[1]) + ": not a tet mesh");
    if (deviceMode) {
      if (!(plungeMm > 0.0 && plungeS > 0.0 && r >= 0.5 && r <= 5.0 && frameSteps >= 1))
        throw InputError(
            "--device: burr radius 0.5..5 mm, --plunge-mm and --plunge-s > 0, --frame-steps >= 1");
      return bench::runDeviceBench(argv[1], std::move(*in.mesh), r, plungeMm, plungeS, chunk,
                                   exactFaces, frameSteps, checksum, scratchDiff);
    }
    render::BoneScene scene;
    scene.setSmoothCuts(!exactFaces);
    scene.setSmoothReshadeInPlace(reshade);
    core::HierarchicalMesh mesh = std::move(*in.mesh);
    const auto t0 = std::chrono::steady_clock::now();
    scene.setMesh(mesh, chunk);
    const double setMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto b = scene.bounds();
    const double y = 0.5 * (b[2] + b[3]);
    const double z = 0.5 * (b[4] + b[5]);
    // What DrillWorkspace::drill does, timed in wall and in this thread's CPU time: on a shared
    // machine a few milliseconds of wall time mostly measure the other processes.
    auto cpuMs = [] {
      timespec ts{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
    };
    auto wallMs = [] {
      return std::chrono::duration<double, std::milli>(
                 std::chrono::steady_clock::now().time_since_epoch())
          .count();
    };
    std::vector<double> erode, erodeCpu, update, updateCpu, changed, projected;
    // Work counts per update (issue 16: what the smooth cut adds to the exact faces).
    std::vector<double> shaded, lookups, dropped, inPlace, movedInPlace, reshaded, faults;
    // Minor page faults of the process (first touches of new memory: kernel time in the CPU time).
    auto minorFaults = [] {
      rusage ru{};
      getrusage(RUSAGE_SELF, &ru);
      return static_cast<double>(ru.ru_minflt);
    };
    std::uint64_t sum = 0;  // --checksum: every update's surface, folded
    core::Vec3 prev{b[1] + r, y, z};
    for (int i = 1; i <= steps; ++i) {
      const core::Vec3 c{b[1] + r - 0.4 * r * i, y, z};
      const core::Capsule cap{prev, c, r};
      prev = c;
      double w0 = wallMs(), c0 = cpuMs();
      const core::StepResult res = mesh.erode(cap);
      const double ew = wallMs() - w0, ec = cpuMs() - c0;
      if (res.changedRoots.empty()) continue;
      w0 = wallMs();
      c0 = cpuMs();
      const double f0 = minorFaults();
      const std::size_t p0 = scene.smoothProjections();
      const render::SurfaceWorkCounts k0 = scene.workCounts();
      scene.addErodedCapsule(cap);
      scene.updateRoots(mesh, res.changedRoots, res.changedCells);
      update.push_back(wallMs() - w0);
      updateCpu.push_back(cpuMs() - c0);
      faults.push_back(minorFaults() - f0);
      erode.push_back(ew);
      erodeCpu.push_back(ec);
      changed.push_back(static_cast<double>(res.changedRoots.size()));
      projected.push_back(static_cast<double>(scene.smoothProjections() - p0));
      const render::SurfaceWorkCounts k1 = scene.workCounts();
      shaded.push_back(static_cast<double>(k1.shadedTriangles - k0.shadedTriangles));
      lookups.push_back(static_cast<double>(k1.cornerLookups - k0.cornerLookups));
      dropped.push_back(static_cast<double>(k1.droppedInside - k0.droppedInside));
      inPlace.push_back(static_cast<double>(k1.projectedInPlace - k0.projectedInPlace));
      movedInPlace.push_back(static_cast<double>(k1.movedInPlace - k0.movedInPlace));
      reshaded.push_back(static_cast<double>(k1.reshadedInPlace - k0.reshadedInPlace));
      if (checksum) sum = sum * 0x100000001B3ull + bench::surfaceChecksum(scene);
    }
    const bench::ScratchDiff sd =
        scratchDiff ? bench::scratchDifferences(scene, mesh) : bench::ScratchDiff{};
    using core::percentile;
    const double updateP50 = percentile(update, 0.5), updateCpuP50 = percentile(updateCpu, 0.5);
    const double erodeP50 = percentile(erode, 0.5), erodeCpuP50 = percentile(erodeCpu, 0.5);
    const double changedP50 = percentile(changed, 0.5);
    // Keys ending in _median are the old spelling of _p50, kept for one release (doc/03).
    std::printf(
        "{\"input\": \"%s\", \"burr_radius_mm\": %.2f, \"steps\": %zu, \"chunks\": %zu, "
        "\"smooth_cuts\": %s, \"set_mesh_ms\": %.1f, \"triangles\": %zu, \"changed_roots_p50\": "
        "%.0f, "
        "\"erode_ms_p50\": %.3f, \"surface_update_ms_p50\": %.3f, "
        "\"surface_update_ms_p95\": %.3f, \"erode_cpu_ms_p50\": %.3f, "
        "\"surface_update_cpu_ms_p50\": %.3f, \"surface_update_cpu_ms_p95\": %.3f, "
        "\"smooth_projections_p50\": %.0f, \"removed_mm3\": %.2f, \"changed_roots_median\": %.0f, "
        "\"erode_ms_median\": %.3f, "
        "\"surface_update_ms_median\": %.3f, \"erode_cpu_ms_median\": %.3f, "
        "\"surface_update_cpu_ms_median\": %.3f, \"shaded_triangles_p50\": %.0f, "
        "\"corner_lookups_p50\": %.0f, \"dropped_inside_p50\": %.0f, "
        "\"projected_in_place_p50\": %.0f, \"moved_in_place_p50\": %.0f, "
        "\"reshaded_in_place_p50\": %.0f, \"page_faults_p50\": %.0f%s%s}\n",
        argv[1], r, update.size(), scene.surfaceProps().size(), exactFaces ? "false" : "true",
        setMs, scene.triangleCount(), changedP50, erodeP50, updateP50, percentile(update, 0.95),
        erodeCpuP50, updateCpuP50, percentile(updateCpu, 0.95), percentile(projected, 0.5),
        mesh.initialVolumeMm3() - mesh.remainingVolumeMm3(), changedP50, erodeP50, updateP50,
        erodeCpuP50, updateCpuP50, percentile(shaded, 0.5), percentile(lookups, 0.5),
        percentile(dropped, 0.5), percentile(inPlace, 0.5), percentile(movedInPlace, 0.5),
        percentile(reshaded, 0.5), percentile(faults, 0.5),
        bench::checksumField(checksum, sum).c_str(),
        bench::scratchField(scratchDiff, sd.differences, sd.triangles).c_str());
  } catch (const std::exception& e) {
    std::cerr << "tetdrill-render-bench: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
