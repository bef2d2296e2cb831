// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill replay REC -o drilled.vtu [--stats S.json] [--surface S.vtp]`: a recorded session
// (core/recording.h) replayed headless through HierarchicalMesh with the recorded parameters. The
// removed volume of every step is compared bit for bit with the recording; the structures named
// in the recording (or given again) are measured as the recording run measured them.
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "replay_support.h"
#include "structure_cli.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/recorded_mesh.h"

namespace tetdrill::cli {

namespace {

namespace fs = std::filesystem;

struct ReplayOptions {
  std::string recording;
  std::string mesh;
  std::string out;
  std::string surface;
  std::string stats;
  StructureCliOptions structures;
};

void runReplay(const ReplayOptions& o) {
  const fs::path out = checkOutput(o.out, "--out", {".vtu"});
  fs::path surface, stats;
  if (!o.surface.empty()) surface = checkOutput(o.surface, "--surface", {".vtp", ".stl"});
  if (!o.stats.empty()) stats = checkOutput(o.stats, "--stats", {".json"});
  requireDistinct({out, surface, stats});
  std::error_code ec;
  if (!fs::is_regular_file(o.recording, ec)) {
    throw InputError("replay: recording '" + o.recording + "' not found");
  }
  const fs::path recFile(o.recording);
  const core::Recording rec = core::readRecording(recFile);
  core::HierarchicalMesh hm = render::loadRecordedMesh(recFile, rec.header, o.mesh);
  std::optional<core::StructureMonitor> monitor =
      recordedStructures(recFile, rec.header, o.structures, hm);
  std::cerr << "tetdrill replay: " << rec.steps.size() << " step(s) of a " << rec.header.source
            << " session on " << hm.rootMesh().numTets() << " root tets\n";

  const ReplayOutcome r = replaySteps(rec, hm, monitor ? &*monitor : nullptr);
  const double initial = hm.initialVolumeMm3();
  const double removed = initial - hm.remainingVolumeMm3();
  const double recorded = recordedRemovedMm3(rec);
  const bool identical = r.mismatchedSteps == 0 && r.fragmentsMatch;
  const bool eventsSame = !monitor || eventsMatch(rec, *monitor);

  nlohmann::ordered_json j;
  j["units"] = {{"length", "mm"}, {"volume", "mm3"}, {"time", "s"}, {"force", "N"}};
  j["recording"] = o.recording;
  j["source"] = rec.header.source;
  j["mesh"] = o.mesh.empty() ? rec.header.mesh : o.mesh;
  j["steps"] = rec.steps.size();
  j["initial_volume_mm3"] = initial;
  j["removed_volume_mm3"] = removed;
  j["remaining_volume_mm3"] = hm.remainingVolumeMm3();
  j["replayed_steps_removed_mm3"] = r.stepSumMm3 + r.fragmentsMm3;
  j["recorded_removed_mm3"] = recorded;
  j["identical_to_recording"] = identical;
  j["mismatched_steps"] = r.mismatchedSteps;
  if (r.mismatchedSteps > 0) j["first_mismatched_step"] = r.firstMismatch;
  if (monitor) {
    std::vector<double> times;
    for (const auto& s : rec.steps) times.push_back(s.tS);
    const auto sj = structuresJson(*monitor, times);
    j["frame"] = sj["frame"];
    j["structures"] = sj["structures"];
    j["warning_events"] = sj["warning_events"];
    j["events_match_recording"] = eventsSame;
    j["protect"] = rec.header.protect;
    addRemovedWithinMargin(j["structures"], hm, *monitor);
  }
  StagedOutputs staged;
  io::writeSubTetsVtu(hm.remainingSubTets(), staged.stage(out));
  if (!surface.empty()) io::writeSurface(hm.visibleSurface(), staged.stage(surface));
  if (!stats.empty()) staged.writeText(stats, j.dump(2) + "\n");
  staged.commit();
  std::cerr << "tetdrill replay: removed " << removed << " of " << initial << " mm3 (recorded "
            << recorded << ")\n";
  if (!identical) {
    std::cerr << "tetdrill replay: warning: " << r.mismatchedSteps
              << " step(s) removed another volume than recorded (first: step " << r.firstMismatch
              << ")" << (r.fragmentsMatch ? "" : "; the fragment deletion differs too") << "\n";
  }
  if (!eventsSame) {
    std::cerr << "tetdrill replay: warning: the warning events differ from the recorded ones\n";
  }
  if (monitor) printStructureSummary(*monitor, "replay");
  std::cerr << "tetdrill replay: wrote " << out.string()
            << (surface.empty() ? "" : ", " + surface.string())
            << (stats.empty() ? "" : ", " + stats.string()) << "\n";
}

}  // namespace

void addReplayCommand(CLI::App& app) {
  auto opts = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Replay a recorded session (.tdrec) headless: the drilled mesh and its statistics");
  cmd->add_option("recording", opts->recording, "REC.tdrec (drill/simulate --record-session, GUI)")
      ->required();
  cmd->add_option("--mesh", opts->mesh,
                  "The mesh to replay on instead of the one the recording names (same root tets "
                  "and volume)");
  cmd->add_option("-o,--out", opts->out, "Remaining sub-tets (.vtu)")->required();
  cmd->add_option("--surface", opts->surface, "Visible surface (.vtp or .stl)");
  cmd->add_option("--stats", opts->stats, "Statistics (.json)");
  addStructureOptions(cmd, opts->structures);
  cmd->callback([opts] { runReplay(*opts); });
}

}  // namespace tetdrill::cli
