// SPDX-License-Identifier: AGPL-3.0-or-later
// Subcommands of `tetdrill`. Each add*Command registers a CLI11 subcommand whose callback does the
// work and throws tetdrill::InputError (exit 2) or tetdrill::Error (exit 3); main() catches them.
#pragma once
#include <CLI/CLI.hpp>

namespace tetdrill::cli {

void addDrillCommand(CLI::App& app);     ///< `tetdrill drill` (cmd_drill.cpp)
void addCtCommands(CLI::App& app);       ///< `tetdrill info`, `tetdrill mesh` (cmd_ct.cpp)
void addSimulateCommand(CLI::App& app);  ///< `tetdrill simulate` (cmd_simulate.cpp)
void addRenderCommand(CLI::App& app);    ///< `tetdrill render` (cmd_render.cpp)
void addReplayCommand(CLI::App& app);    ///< `tetdrill replay` (cmd_replay.cpp)
void addReportCommand(CLI::App& app);    ///< `tetdrill report` (cmd_report.cpp)
void addCompareCommand(CLI::App& app);   ///< `tetdrill compare` (cmd_compare.cpp)

}  // namespace tetdrill::cli
