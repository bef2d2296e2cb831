// SPDX-License-Identifier: AGPL-3.0-or-later
#include "session_record.h"

#include "cli_support.h"

namespace tetdrill::cli {

void addRecordSessionOption(CLI::App* cmd, std::string& out) {
  cmd->add_option("--record-session", out,
                  "Record every step (burr, spin, force, removed volume, warning events) to "
                  "OUT.tdrec for `tetdrill replay` and `tetdrill report`");
}

std::filesystem::path checkRecordSession(const std::string& out) {
  if (out.empty()) return {};
  return checkOutput(out, "--record-session", {".tdrec"});
}

core::RecordingHeader recordingHeader(const std::string& source, const std::string& meshName,
                                      const core::HierarchicalMesh& mesh, double burrRadiusMm,
                                      const StructureCliOptions& s,
                                      const io::StructureInputs& parsed) {
  core::RecordingHeader h;
  h.source = source;
  h.mesh = meshName;
  h.meshRootTets = mesh.rootMesh().numTets();
  h.meshVolumeMm3 = mesh.initialVolumeMm3();
  h.dMax = mesh.params().dMax;
  h.aMinMm2 = mesh.params().aMin;
  h.burrRadiusMm = burrRadiusMm;
  if (!parsed.labelMap.empty()) {
    h.labelMap = s.labelMap;
    h.labelTable = s.labelTable;
    h.structureChoices = s.structure;
    h.boneLabels = s.boneLabels;
    h.marginMm = parsed.marginMm;
    h.protect = s.protect;
  }
  return h;
}

core::RecordedStep kinematicStep(const core::Capsule& burr, double tS, double removedMm3) {
  core::RecordedStep s;
  s.tS = tS;
  s.burr = burr;
  s.erosion = core::StepErosion::Kinematic;
  s.removedMm3 = removedMm3;
  return s;
}

void writeSimulateRecording(const std::filesystem::path& file, const std::string& meshName,
                            const core::HierarchicalMesh& mesh, const haptics::SimulatorConfig& cfg,
                            double forceLimitN, const StructureCliOptions& structures,
                            const io::StructureInputs& parsed,
                            std::vector<core::RecordedStep> steps,
                            const core::StructureMonitor* monitor) {
  core::Recording rec;
  rec.header =
      recordingHeader("simulate", meshName, mesh, cfg.tool.burrRadiusMm, structures, parsed);
  rec.header.forces = true;
  rec.header.forceLimitN = forceLimitN;
  rec.header.specificEnergyJPerMm3 = cfg.budget.specificEnergyJPerMm3;
  rec.header.minDensityHu = cfg.budget.minDensityHu;
  // The burr (issue 13): the header's `burr` key, which older readers keep unchanged.
  rec.header.burr = cfg.drill.burr;
  rec.steps = std::move(steps);
  if (monitor != nullptr) addMonitorEvents(rec, *monitor);
  core::writeRecording(file, rec);
}

void addMonitorEvents(core::Recording& rec, const core::StructureMonitor& m) {
  for (const core::WarningEvent& e : m.events()) {
    rec.events.push_back({e.step, m.structures()[e.structure].name, e.level, e.previous,
                          e.distanceMm, e.burrCentre});
  }
}

}  // namespace tetdrill::cli
