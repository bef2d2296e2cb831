// SPDX-License-Identifier: AGPL-3.0-or-later
#include "replay_support.h"

#include <cmath>
#include <cstring>

#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/recorded_mesh.h"

namespace tetdrill::cli {

namespace fs = std::filesystem;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

StructureCliOptions recordedStructureOptions(const fs::path& rec, const core::RecordingHeader& h,
                                             const StructureCliOptions& given) {
  StructureCliOptions o;
  if (wantsStructures(given)) {
    o = given;
  } else if (!h.labelMap.empty()) {
    o.labelMap = render::resolveRecorded(h.labelMap, rec).string();
    if (!h.labelTable.empty()) o.labelTable = render::resolveRecorded(h.labelTable, rec).string();
    o.structure = h.structureChoices;
    o.boneLabels = h.boneLabels;
    o.margin = render::recordedNumber(h.marginMm);
    std::error_code ec;
    if (!fs::is_regular_file(o.labelMap, ec)) {
      throw InputError(rec.string() + ": label map '" + h.labelMap +
                       "' named in the recording not found (give --structures FILE)");
    }
    if (!o.labelTable.empty() && !fs::is_regular_file(o.labelTable, ec)) {
      throw InputError(rec.string() + ": label table '" + h.labelTable +
                       "' named in the recording not found (give --structures and --label-table)");
    }
  }
  o.protect = h.protect;
  if (h.protect && o.labelMap.empty()) {
    throw InputError(rec.string() + ": recorded with --protect but names no structures");
  }
  return o;
}

std::optional<core::StructureMonitor> recordedStructures(const fs::path& rec,
                                                         const core::RecordingHeader& h,
                                                         const StructureCliOptions& given,
                                                         core::HierarchicalMesh& mesh) {
  const StructureCliOptions o = recordedStructureOptions(rec, h, given);
  if (o.labelMap.empty()) return std::nullopt;
  std::optional<core::StructureMonitor> monitor;
  monitor.emplace(io::loadStructures(parseStructureInputs(o)));
  mesh.setProtection(protectionFor(o, *monitor));  // null without --protect
  return monitor;
}

ReplayOutcome replaySteps(const core::Recording& rec, core::HierarchicalMesh& mesh,
                          core::StructureMonitor* monitor) {
  ReplayOutcome out;
  core::ErosionBudget budget;
  budget.specificEnergyJPerMm3 = rec.header.specificEnergyJPerMm3;
  budget.minDensityHu = rec.header.minDensityHu;
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    const core::RecordedStep& s = rec.steps[i];
    if (monitor != nullptr) monitor->observe(i, s.burr);
    core::StepResult res;
    if (s.erosion == core::StepErosion::Kinematic) {
      res = mesh.erode(s.burr);
    } else if (s.erosion == core::StepErosion::Budget) {
      budget.energyJ = s.energyJ;
      budget.specificEnergyJPerMm3 = core::specificEnergyAtStep(rec, i);  // burr changes
      res = mesh.erode(s.burr, budget);
    }
    const double removed = res.removedVolumeMm3;
    if (!res.changedRoots.empty()) out.cutCapsules.push_back(core::cutCapsule(s.burr, res));
    out.stepSumMm3 += removed;
    if (!sameBits(removed, s.removedMm3)) {
      if (out.mismatchedSteps == 0) out.firstMismatch = i;
      ++out.mismatchedSteps;
    }
  }
  if (rec.hasFragments) {
    core::StepResult chips;
    (void)mesh.fragments(rec.header.minFragmentMm3, &chips);
    out.fragmentsMm3 = chips.removedVolumeMm3;
    out.fragmentsMatch = sameBits(out.fragmentsMm3, rec.fragmentsRemovedMm3);
  }
  return out;
}

double recordedRemovedMm3(const core::Recording& rec) {
  return (rec.steps.empty() ? 0.0 : rec.steps.back().cumulativeMm3) + rec.fragmentsRemovedMm3;
}

bool eventsMatch(const core::Recording& rec, const core::StructureMonitor& m) {
  if (rec.events.size() != m.events().size()) return false;
  for (std::size_t i = 0; i < rec.events.size(); ++i) {
    const core::RecordedEvent& a = rec.events[i];
    const core::WarningEvent& b = m.events()[i];
    if (a.step != b.step || a.structure != m.structures()[b.structure].name || a.level != b.level ||
        a.previous != b.previous || !sameBits(a.distanceMm, b.distanceMm)) {
      return false;
    }
  }
  return true;
}

}  // namespace tetdrill::cli
