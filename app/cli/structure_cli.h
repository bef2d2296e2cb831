// SPDX-License-Identifier: AGPL-3.0-or-later
// The structures-at-risk options shared by `tetdrill mesh`, `drill` and `simulate`
// (--structures, --label-table, --structure, --bone-labels, --margin) and their report (stats
// JSON and stderr lines).
#pragma once
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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
};

/// Registers the options on a subcommand.
void addStructureOptions(CLI::App* cmd, StructureCliOptions& o);

/// True when --structures was given.
inline bool wantsStructures(const StructureCliOptions& o) { return !o.labelMap.empty(); }

/// Validates the options (files exist, numbers parse); throws InputError naming the option.
io::StructureInputs parseStructureInputs(const StructureCliOptions& o);

/// Parses "25,26,27" (label values > 0); throws InputError naming `option`.
std::vector<std::int32_t> parseLabelList(const std::string& text, const std::string& option);

/// The stats JSON of a run: per structure the closest approach and the ordered warning events.
/// `stepTimes` (may be empty) gives the time (s) of each step.
nlohmann::ordered_json structuresJson(const core::StructureMonitor& monitor,
                                      const std::vector<double>& stepTimes = {});

/// One stderr line per structure (closest approach) and per warning event.
void printStructureSummary(const core::StructureMonitor& monitor, const std::string& command);

}  // namespace tetdrill::cli
