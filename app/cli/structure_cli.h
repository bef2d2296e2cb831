// SPDX-License-Identifier: AGPL-3.0-or-later
// The structures-at-risk options shared by `tetdrill mesh`, `drill` and `simulate`
// (--structures, --label-table, --structure, --bone-labels, --margin) and their report (stats
// JSON and stderr lines).
#pragma once
#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/protection.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/io/structures.h"

namespace tetdrill::cli {

/// Raw option text (parsed by parseStructureInputs so that every problem is an InputError).
struct StructureCliOptions {
  std::string labelMap;
  std::string labelTable;
  std::vector<std::string> structure;
  std::string boneLabels;
  std::string margin = "1.0";
  bool protect = false;  ///< --protect: sub-tets within a margin are undrillable
};

/// Registers the options on a subcommand.
void addStructureOptions(CLI::App* cmd, StructureCliOptions& o);

/// True when --structures was given.
inline bool wantsStructures(const StructureCliOptions& o) { return !o.labelMap.empty(); }

/// Validates the options (files exist, numbers parse); throws InputError naming the option.
io::StructureInputs parseStructureInputs(const StructureCliOptions& o);

/// Parses "25,26,27" (label values > 0); throws InputError naming `option`.
std::vector<std::int32_t> parseLabelList(const std::string& text, const std::string& option);

/// --protect: the Protection of the monitor's structures, given to the mesh; null without
/// --protect.
std::shared_ptr<const core::Protection> protectionFor(const StructureCliOptions& o,
                                                      const core::StructureMonitor& monitor);

/// Adds to each entry of structuresJson(...)["structures"] the volume removed within that
/// structure's margin (`removed_within_margin_mm3`, from the erased sub-tets of `mesh`).
void addRemovedWithinMargin(nlohmann::ordered_json& structures, const core::HierarchicalMesh& mesh,
                            const core::StructureMonitor& monitor);

/// With --protect, one stderr line naming the structures whose margin stopped the cut (those
/// the burr entered); `keptLeaves` (when known) counts the sub-tets kept for it.
void printProtectionSummary(const core::StructureMonitor& monitor, const std::string& command,
                            long long keptLeaves = -1);

/// The stats JSON of a run: per structure the closest approach and the ordered warning events.
/// `stepTimes` (may be empty) gives the time (s) of each step.
nlohmann::ordered_json structuresJson(const core::StructureMonitor& monitor,
                                      const std::vector<double>& stepTimes = {});

/// One stderr line per structure (closest approach) and per warning event.
void printStructureSummary(const core::StructureMonitor& monitor, const std::string& command);

}  // namespace tetdrill::cli
