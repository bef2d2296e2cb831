// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-render-bench --device (bench_surface_device.cpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::bench {

/// A scripted device plunges a burr of `radiusMm` plungeMm deep into `mesh` (from its +x side) in
/// plungeS seconds through the haptics Simulator; prints one JSON line with the per-step
/// render-cell surface update (BoneScene::updateCellsFrom from the step surfaces, the entries of
/// frameSteps collision steps merged into one update, as the GUI's frame takes them). When the
/// run ends, the entries queued after the last frame are shown as DeviceDrill::finish() shows
/// them (untimed; "entries_at_end"). With `checksum`, also the final surface's fingerprint, with
/// `scratchDiff` its difference from a from-scratch scene of the simulator's final mesh
/// (bench_surface_checksum.h). Returns 0.
int runDeviceBench(const std::string& input, core::HierarchicalMesh mesh, double radiusMm,
                   double plungeMm, double plungeS, std::size_t rootsPerChunk, bool exactFaces,
                   int frameSteps, bool checksum, bool scratchDiff = false);

/// `, "surface_checksum": "HEX"` when `on`, else empty (the JSON lines' last field).
std::string checksumField(bool on, std::uint64_t sum);
/// `, "scratch_differences": N, "scratch_triangles": M` when `on` (M: the triangles of the
/// from-scratch scene, to set against "triangles"), else empty.
std::string scratchField(bool on, std::size_t differences, std::size_t scratchTriangles);

}  // namespace tetdrill::bench
