// SPDX-License-Identifier: AGPL-3.0-or-later
#include "structure_cli.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "tetdrill/core/error.h"

namespace tetdrill::cli {

void addStructureOptions(CLI::App* cmd, StructureCliOptions& o) {
  cmd->add_option("--structures", o.labelMap,
                  "Label map of structures at risk beside the CT (.seg.nrrd, .nrrd, .nii[.gz], "
                  ".mha), LPS mm");
  cmd->add_option("--label-table", o.labelTable,
                  "Names/colours by label: JSON, ITK-SNAP label description, Slicer colour "
                  "table or TSV");
  cmd->add_option("--structure", o.structure,
                  "LABEL[=NAME]: only these structures (repeatable; default every label present)");
  cmd->add_option("--bone-labels", o.boneLabels, "Labels that are drillable bone, e.g. 25,26,32");
  cmd->add_option("--margin", o.margin, "Safety margin of every structure, mm (default 1.0)");
  cmd->add_flag("--protect", o.protect,
                "Safe planning: sub-tets within a structure's margin are undrillable");
}

std::vector<std::int32_t> parseLabelList(const std::string& text, const std::string& option) {
  std::vector<std::int32_t> out;
  if (text.empty()) return out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v <= 0 || v > 0x7fffffff) {
      throw InputError(option + ": '" + item + "' in '" + text + "' is not a label > 0");
    }
    out.push_back(static_cast<std::int32_t>(v));
  }
  if (text.back() == ',') throw InputError(option + ": '" + text + "' ends with ','");
  return out;
}

io::StructureInputs parseStructureInputs(const StructureCliOptions& o) {
  io::StructureInputs in;
  std::error_code ec;
  const bool any =
      !o.labelTable.empty() || !o.structure.empty() || !o.boneLabels.empty() || o.protect;
  if (o.labelMap.empty()) {
    if (any) {
      throw InputError(
          "--label-table/--structure/--bone-labels/--protect need --structures LABELMAP");
    }
    return in;
  }
  if (!std::filesystem::is_regular_file(o.labelMap, ec)) {
    throw InputError("--structures: '" + o.labelMap + "' not found");
  }
  in.labelMap = o.labelMap;
  if (!o.labelTable.empty()) {
    if (!std::filesystem::is_regular_file(o.labelTable, ec)) {
      throw InputError("--label-table: '" + o.labelTable + "' not found");
    }
    in.labelTable = o.labelTable;
  }
  for (const auto& s : o.structure) in.choices.push_back(io::parseStructureChoice(s));
  in.boneLabels = parseLabelList(o.boneLabels, "--bone-labels");
  char* end = nullptr;
  in.marginMm = std::strtod(o.margin.c_str(), &end);
  if (o.margin.empty() || *end != '\0' || !std::isfinite(in.marginMm) || in.marginMm <= 0) {
    throw InputError("--margin: '" + o.margin + "' is not a distance > 0 mm");
  }
  return in;
}

std::shared_ptr<const core::Protection> protectionFor(const StructureCliOptions& o,
                                                      const core::StructureMonitor& monitor) {
  if (!o.protect) return nullptr;
  return std::make_shared<const core::Protection>(monitor.structures());
}

void addRemovedWithinMargin(nlohmann::ordered_json& structures, const core::HierarchicalMesh& mesh,
                            const core::StructureMonitor& monitor) {
  const core::SubTetMesh removed = mesh.removedSubTets();
  const core::Protection zones(monitor.structures());
  for (std::size_t i = 0; i < monitor.structures().size() && i < structures.size(); ++i) {
    structures[i]["removed_within_margin_mm3"] =
        core::volumeWithinMarginMm3(zones, i, removed.points, removed.tets);
  }
}

void printProtectionSummary(const core::StructureMonitor& m, const std::string& command,
                            long long keptLeaves) {
  std::string names;
  for (std::size_t i = 0; i < m.structures().size(); ++i) {
    const auto& c = m.closest()[i];
    if (!c.measured || c.distanceMm >= m.structures()[i].marginMm) continue;
    names += (names.empty() ? "" : ", ") + m.structures()[i].name;
  }
  if (names.empty() && keptLeaves <= 0) return;
  std::ostringstream s;
  s << "tetdrill " << command << ": --protect stopped the cut at the margin of "
    << (names.empty() ? std::string("a structure") : names);
  if (keptLeaves >= 0) {
    s << " (" << keptLeaves << " deepest sub-tet(s) kept, counted once per step)";
  }
  std::cerr << s.str() << "\n";
}

nlohmann::ordered_json structuresJson(const core::StructureMonitor& m,
                                      const std::vector<double>& stepTimes) {
  nlohmann::ordered_json j;
  j["frame"] = "LPS";
  j["distance"] = "burr surface to structure (signed distance at the burr centre minus radius), mm";
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < m.structures().size(); ++i) {
    const auto& s = m.structures()[i];
    const auto& c = m.closest()[i];
    nlohmann::ordered_json e;
    e["name"] = s.name;
    e["label"] = s.label;
    e["rgb"] = s.rgb;
    e["margin_mm"] = s.marginMm;
    if (c.measured) {
      nlohmann::ordered_json ca;
      ca["distance_mm"] = c.distanceMm;
      ca["step"] = c.step;
      if (c.step < stepTimes.size()) ca["time_s"] = stepTimes[c.step];
      ca["burr_centre_mm"] = c.burrCentre;
      ca["closest_point_mm"] = c.closestPoint;
      ca["level"] = core::warningLevelName(core::classifyDistance(c.distanceMm, s.marginMm));
      e["closest_approach"] = ca;
    }
    list.push_back(e);
  }
  j["structures"] = list;
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const auto& ev : m.events()) {
    nlohmann::ordered_json e;
    e["step"] = ev.step;
    if (ev.step < stepTimes.size()) e["time_s"] = stepTimes[ev.step];
    e["structure"] = m.structures()[ev.structure].name;
    e["level"] = core::warningLevelName(ev.level);
    e["previous"] = core::warningLevelName(ev.previous);
    e["distance_mm"] = ev.distanceMm;
    e["burr_centre_mm"] = ev.burrCentre;
    events.push_back(e);
  }
  j["warning_events"] = events;
  return j;
}

void printStructureSummary(const core::StructureMonitor& m, const std::string& command) {
  for (std::size_t i = 0; i < m.structures().size(); ++i) {
    const auto& c = m.closest()[i];
    if (!c.measured) continue;
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << "tetdrill " << command << ": "
      << m.structures()[i].name << ": closest approach " << c.distanceMm << " mm at step " << c.step
      << " (" << c.burrCentre[0] << ", " << c.burrCentre[1] << ", " << c.burrCentre[2]
      << " mm LPS)";
    std::cerr << s.str() << "\n";
  }
  for (const auto& e : m.events()) {
    if (e.level <= e.previous) continue;  // print the escalations; the JSON has every change
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << "tetdrill " << command << ": warning: step "
      << e.step << ": " << m.structures()[e.structure].name << " "
      << core::warningLevelName(e.level) << " (" << e.distanceMm << " mm)";
    std::cerr << s.str() << "\n";
  }
}

}  // namespace tetdrill::cli
