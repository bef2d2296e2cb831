// SPDX-License-Identifier: AGPL-3.0-or-later
// `--record-session OUT.tdrec` on `tetdrill drill` and `simulate` (core/recording.h): the header
// built from the run's options, the steps collected during the run, the warning events taken
// from the structure monitor afterwards, and the file written with the run's other outputs.
#pragma once
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

#include "structure_cli.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::cli {

/// Registers --record-session on a subcommand.
void addRecordSessionOption(CLI::App* cmd, std::string& out);

/// The checked output path (empty when not asked for): must end in .tdrec.
std::filesystem::path checkRecordSession(const std::string& out);

/// The header of a run: `source` ("drill", "simulate"), the mesh as given and the hierarchical
/// mesh built from it (root count, volume, erosion parameters), the burr radius and the structure
/// options as given (paths kept as typed).
core::RecordingHeader recordingHeader(const std::string& source, const std::string& meshName,
                                      const core::HierarchicalMesh& mesh, double burrRadiusMm,
                                      const StructureCliOptions& structures,
                                      const io::StructureInputs& parsed);

/// A step of `tetdrill drill`: kinematic erosion, spinning, no force.
core::RecordedStep kinematicStep(const core::Capsule& burr, double tS, double removedMm3);

// A step of `tetdrill simulate`: haptics::recordedStep (tetdrill/haptics/step_recording.h).

/// Writes the recording of a `simulate` run to `file` (a staged output): header from the mesh
/// (after the run: its root count and initial volume are those of the start), `cfg` (burr,
/// budget) and the run's force limit; `monitor` may be null.
void writeSimulateRecording(const std::filesystem::path& file, const std::string& meshName,
                            const core::HierarchicalMesh& mesh, const haptics::SimulatorConfig& cfg,
                            double forceLimitN, const StructureCliOptions& structures,
                            const io::StructureInputs& parsed,
                            std::vector<core::RecordedStep> steps,
                            const core::StructureMonitor* monitor);

/// Appends the monitor's warning events (by structure name) to the recording.
void addMonitorEvents(core::Recording& rec, const core::StructureMonitor& monitor);

}  // namespace tetdrill::cli
