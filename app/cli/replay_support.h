// SPDX-License-Identifier: AGPL-3.0-or-later
// What `tetdrill replay` and `tetdrill report` share: the mesh and structures a recording names
// (checked against the recording's identity of its mesh) and the replay of its steps through
// HierarchicalMesh with the recorded parameters.
#pragma once
#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "structure_cli.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/core/structure_monitor.h"

namespace tetdrill::cli {

// The recorded mesh is found and checked by render::resolveRecorded / render::loadRecordedMesh
// (tetdrill/render/recorded_mesh.h), shared with the GUI's replay.

/// The structures of a recording and the monitor of them (empty without structures); with
/// --protect recorded, gives `mesh` the same Protection the run had (setProtection).
std::optional<core::StructureMonitor> recordedStructures(const std::filesystem::path& rec,
                                                         const core::RecordingHeader& header,
                                                         const StructureCliOptions& given,
                                                         core::HierarchicalMesh& mesh);

/// What a replay did compared with the recording.
struct ReplayOutcome {
  double stepSumMm3 = 0.0;          ///< sum of the replayed steps' removed volumes
  double fragmentsMm3 = 0.0;        ///< replayed fragment deletion
  std::size_t mismatchedSteps = 0;  ///< steps whose removed volume differs in any bit
  std::size_t firstMismatch = std::numeric_limits<std::size_t>::max();
  bool fragmentsMatch = true;
  /// Per step that changed the mesh, in order: the capsule it really cut (core::cutCapsule: a
  /// budget-limited step's is thinner than its burr), what shades the replayed cut.
  std::vector<core::Capsule> cutCapsules;
};

/// Replays every step of `rec` through `mesh` (erode, erode with the recorded budget, or nothing,
/// as recorded), then the fragment deletion; `monitor` (may be null) observes each step's burr
/// before it erodes, as the recording run did.
ReplayOutcome replaySteps(const core::Recording& rec, core::HierarchicalMesh& mesh,
                          core::StructureMonitor* monitor);

/// The recorded total: last cumulative volume plus the fragments.
double recordedRemovedMm3(const core::Recording& rec);

/// True when the monitor's events equal the recorded ones (step, structure, levels, distance).
bool eventsMatch(const core::Recording& rec, const core::StructureMonitor& monitor);

}  // namespace tetdrill::cli
