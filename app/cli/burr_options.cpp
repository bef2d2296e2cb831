// SPDX-License-Identifier: AGPL-3.0-or-later
#include "burr_options.h"

#include <iostream>

#include "cli_support.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/burr.h"
#include "tetdrill/haptics/pedal.h"

namespace tetdrill::cli {
namespace {

/// "burr: ..." / "pedal: ..." from the library, in this program's option names.
[[noreturn]] void rethrowAs(const InputError& e, const std::string& libPrefix,
                            const std::string& option) {
  std::string m = e.what();
  if (m.rfind(libPrefix, 0) == 0) m = option + m.substr(libPrefix.size());
  throw InputError(m);
}

}  // namespace

haptics::Burr findCliBurr(const std::string& burr, const std::string& burrs) {
  std::string folder;
  try {
    folder = haptics::burrFolder(burrs);
  } catch (const InputError& e) {
    rethrowAs(e, "burr folder: ", "--burrs: ");
  }
  const std::vector<haptics::Burr> catalogue = haptics::loadBurrCatalogue(folder);
  try {
    return haptics::findBurr(catalogue, burr);
  } catch (const InputError& e) {
    rethrowAs(e, "burr: ", "--burr: ");
  }
}

void addBurrsOption(CLI::App* cmd, std::string& burrs) {
  cmd->add_option("--burrs", burrs,
                  "Burr catalogue folder (default: $TETDRILL_BURRS, the installed or the source "
                  "tree's data/burrs)");
}

void addDrillOptions(CLI::App* cmd, DrillCliOptions& o) {
  cmd->add_option("--burr", o.burr,
                  "Burr from the catalogue, TYPE:DIAMETER_MM (cutting:1..6, diamond:1..6); sets "
                  "the radius (overrides --radius), stiffness, cutting efficiency and friction, "
                  "and turns on the drill's speed and load model");
  addBurrsOption(cmd, o.burrs);
  cmd->add_option("--pedal", o.pedal,
                  "Foot pedal for the spin: scripted:PATH.csv (t,level 0..1), hid or hid:VID:PID "
                  "(profiles in data/devices/pedals); default: the device's spin button");
  cmd->add_option("--max-rpm", o.maxRpm,
                  "Drill speed at full pedal, 1000..200000 rpm (default 80000; with --burr or "
                  "--pedal)");
}

void applyDrillOptions(const DrillCliOptions& o, const std::string& deviceProfiles,
                       haptics::SimulatorConfig& cfg) {
  if (!o.burrs.empty() && o.burr.empty()) throw InputError("--burrs: needs --burr");
  if (!o.maxRpm.empty() && o.burr.empty() && o.pedal.empty()) {
    throw InputError("--max-rpm: needs --burr or --pedal (the drill model)");
  }
  if (!o.burr.empty()) haptics::applyBurr(cfg, findCliBurr(o.burr, o.burrs));
  if (!o.maxRpm.empty()) {
    const double rpm = parseNumber(o.maxRpm, "--max-rpm");
    if (rpm < 1000 || rpm > 200000) {
      throw InputError("--max-rpm: must be 1000..200000, got " + o.maxRpm);
    }
    cfg.drill.spin.maxRpm = rpm;
  }
  if (!o.pedal.empty()) {
    try {
      cfg.drill.pedal = haptics::makePedal(o.pedal, deviceProfiles);
    } catch (const InputError& e) {
      rethrowAs(e, "pedal: ", "--pedal: ");
    }
    cfg.drill.enabled = true;
  }
}

void printDrillSummary(const haptics::SimulationStats& s, const char* command) {
  if (!s.drillModel) return;
  std::cout << command << ": burr " << (s.burr.empty() ? "(none chosen)" : s.burr) << ", spin by "
            << (s.pedal.empty() ? "the spin button" : s.pedal) << ": mean " << s.meanRpm
            << " rpm, peak " << s.peakRpm << " rpm, stalled " << s.timeStalledS << " s\n";
}

}  // namespace tetdrill::cli
