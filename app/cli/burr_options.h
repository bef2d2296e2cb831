// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill simulate` options of the drill model (issue 13): --burr TYPE:MM from the burr
// catalogue (data/burrs), --burrs DIR, --pedal scripted:PATH.csv|hid|hid:VID:PID, --max-rpm.
// Kept out of cmd_simulate.cpp so that file only registers and applies them.
#pragma once
#include <CLI/CLI.hpp>

#include <string>

#include "tetdrill/haptics/burr.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::cli {

struct DrillCliOptions {
  std::string burr;
  std::string burrs;
  std::string pedal;
  std::string maxRpm;
};

/// The burr named by --burr in the catalogue of --burrs (or the default folder), with the errors
/// in these options' names: InputError (exit 2) for an unknown burr or a bad catalogue file.
haptics::Burr findCliBurr(const std::string& burr, const std::string& burrs);

/// Registers --burrs DIR (the catalogue folder findCliBurr searches) on a subcommand.
void addBurrsOption(CLI::App* cmd, std::string& burrs);

/// Registers the options on a subcommand.
void addDrillOptions(CLI::App* cmd, DrillCliOptions& o);

/// Applies them to `cfg` (burr: radius, stiffness, specific energy, friction; pedal; speed) and
/// turns the drill model on when any was given. `deviceProfiles` is --profiles (the pedal
/// profiles are its pedals/ sub-folder). InputError (exit 2) on an unknown burr, a bad catalogue
/// file, a pedal not found.
void applyDrillOptions(const DrillCliOptions& o, const std::string& deviceProfiles,
                       haptics::SimulatorConfig& cfg);

/// One line about the drill after the run (nothing when the model was off).
void printDrillSummary(const haptics::SimulationStats& s, const char* command);

}  // namespace tetdrill::cli
