// SPDX-License-Identifier: AGPL-3.0-or-later
// Reads the `.tdrec` line format (doc/03-formats.md) strictly: every problem is one
// "FILE:LINE: problem" InputError.
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>

#include "recording_format.h"
#include "tetdrill/core/csv.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/recording.h"

namespace tetdrill::core {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kStepCells = 21;
constexpr std::size_t kBurrCells = 5;
constexpr std::size_t kEventCells = 9;

/// Errors of the reader: "FILE:LINE: problem".
struct Where {
  std::string file;
  std::size_t line = 0;
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(file + ":" + std::to_string(line) + ": " + problem);
  }
};

double parseDouble(const Where& w, const std::string& text, const std::string& what) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) {
    w.fail(what + " '" + text.substr(0, 40) + "' is not a finite number");
  }
  return v;
}

std::uint64_t parseCount(const Where& w, const std::string& text, const std::string& what) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end) {
    w.fail(what + " '" + text.substr(0, 40) + "' is not a whole number");
  }
  return v;
}

bool parseBool(const Where& w, const std::string& text, const std::string& what) {
  if (text == "0") return false;
  if (text == "1") return true;
  w.fail(what + " '" + text.substr(0, 40) + "' is not 0 or 1");
}

std::string decode(const Where& w, const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    unsigned v = 0;
    if (i + 2 >= s.size()) w.fail("'%' escape cut short");
    const std::string hex = s.substr(i + 1, 2);
    const auto r = std::from_chars(hex.data(), hex.data() + hex.size(), v, 16);
    if (hex.size() != 2 || r.ec != std::errc() || r.ptr != hex.data() + 2) {
      w.fail("bad '%' escape '%" + hex + "'");
    }
    out += static_cast<char>(v);
    i += 2;
  }
  return out;
}

WarningLevel parseLevel(const Where& w, const std::string& text) {
  for (int l = 0; l <= 3; ++l) {
    if (text == warningLevelName(static_cast<WarningLevel>(l))) {
      return static_cast<WarningLevel>(l);
    }
  }
  w.fail("unknown warning level '" + text.substr(0, 40) + "'");
}

const std::set<std::string>& knownKeys() {
  static const std::set<std::string> keys = {"source",
                                             "mesh",
                                             "mesh_root_tets",
                                             "mesh_volume_mm3",
                                             "dmax",
                                             "amin_mm2",
                                             "min_fragment_mm3",
                                             "specific_energy_j_per_mm3",
                                             "min_density_hu",
                                             "start_s",
                                             "burr_radius_mm",
                                             "forces",
                                             "force_limit_n",
                                             "structures",
                                             "label_table",
                                             "structure",
                                             "bone_labels",
                                             "margin_mm",
                                             "protect",
                                             "units",
                                             "frame",
                                             "columns_s",
                                             "columns_e",
                                             "columns_b",
                                             "burr"};
  return keys;
}

void applyKey(const Where& w, RecordingHeader& h, const std::string& key,
              const std::string& value) {
  auto nonNeg = [&](const std::string& what) {
    const double v = parseDouble(w, value, what);
    if (v < 0) w.fail(what + " must be >= 0");
    return v;
  };
  if (key == "source") {
    if (!isRecordingSource(value)) w.fail("source '" + value + "' is not gui, drill or simulate");
    h.source = value;
  } else if (key == "mesh") {
    if (value.empty()) w.fail("mesh is empty");
    h.mesh = value;
  } else if (key == "mesh_root_tets") {
    h.meshRootTets = parseCount(w, value, key);
    if (h.meshRootTets == 0) w.fail("mesh_root_tets must be > 0");
  } else if (key == "mesh_volume_mm3") {
    h.meshVolumeMm3 = parseDouble(w, value, key);
    if (!(h.meshVolumeMm3 > 0)) w.fail("mesh_volume_mm3 must be > 0");
  } else if (key == "dmax") {
    const std::uint64_t d = parseCount(w, value, key);
    if (d > 20) w.fail("dmax must be 0..20");
    h.dMax = static_cast<int>(d);
  } else if (key == "amin_mm2") {
    h.aMinMm2 = nonNeg(key);
  } else if (key == "min_fragment_mm3") {
    h.minFragmentMm3 = nonNeg(key);
  } else if (key == "specific_energy_j_per_mm3") {
    h.specificEnergyJPerMm3 = nonNeg(key);
  } else if (key == "min_density_hu") {
    h.minDensityHu = parseDouble(w, value, key);
  } else if (key == "start_s") {
    h.startS = parseDouble(w, value, key);
  } else if (key == "burr_radius_mm") {
    h.burrRadiusMm = parseDouble(w, value, key);
    if (!(h.burrRadiusMm > 0)) w.fail("burr_radius_mm must be > 0");
  } else if (key == "burr") {
    h.burr = value;
  } else if (key == "forces") {
    h.forces = parseBool(w, value, key);
  } else if (key == "force_limit_n") {
    h.forceLimitN = nonNeg(key);
  } else if (key == "structures") {
    h.labelMap = value;
  } else if (key == "label_table") {
    h.labelTable = value;
  } else if (key == "structure") {
    h.structureChoices.push_back(value);
  } else if (key == "bone_labels") {
    h.boneLabels = value;
  } else if (key == "margin_mm") {
    h.marginMm = parseDouble(w, value, key);
    if (!(h.marginMm > 0)) w.fail("margin_mm must be > 0");
  } else if (key == "protect") {
    h.protect = parseBool(w, value, key);
  } else if (key == "units") {
    if (value != kUnits) w.fail("units '" + value.substr(0, 60) + "' are not '" + kUnits + "'");
  } else if (key == "columns_s" || key == "columns_e" || key == "columns_b") {
    const char* want = key == "columns_s"   ? kStepColumns
                       : key == "columns_e" ? kEventColumns
                                            : kBurrColumns;
    if (value != want) w.fail(key + " differs from this version's columns");
  }  // "frame": descriptive only
}

void parseStep(const Where& w, const std::vector<std::string>& c, Recording& rec, double& sum) {
  if (c.size() != kStepCells) {
    w.fail("step row has " + std::to_string(c.size()) + " cells, expected " +
           std::to_string(kStepCells));
  }
  if (rec.hasFragments) w.fail("step row after the fragments row");
  const std::uint64_t index = parseCount(w, c[1], "step");
  if (index != rec.steps.size()) {
    w.fail("step " + c[1] + " out of order (expected " + std::to_string(rec.steps.size()) + ")");
  }
  RecordedStep s;
  std::size_t k = 2;
  auto next = [&](const char* what) { return parseDouble(w, c[k++], what); };
  s.tS = next("t_s");
  if (!rec.steps.empty() && s.tS < rec.steps.back().tS) w.fail("time goes backwards");
  for (int j = 0; j < 3; ++j) s.burr.a[j] = next("a");
  for (int j = 0; j < 3; ++j) s.burr.b[j] = next("b");
  s.burr.radius = next("radius_mm");
  if (!(s.burr.radius > 0)) w.fail("radius_mm must be > 0");
  for (int j = 0; j < 3; ++j) s.axis[j] = next("axis");
  s.spinning = parseBool(w, c[k++], "spin");
  const std::uint64_t mode = parseCount(w, c[k++], "erode");
  if (mode > 2) w.fail("erode must be 0, 1 or 2");
  s.erosion = static_cast<StepErosion>(mode);
  s.energyJ = next("energy_j");
  if (s.energyJ < 0) w.fail("energy_j must be >= 0");
  for (int j = 0; j < 3; ++j) s.forceN[j] = next("force");
  s.removedMm3 = next("removed_mm3");
  if (s.removedMm3 < 0) w.fail("removed_mm3 must be >= 0");
  s.cumulativeMm3 = next("cumulative_mm3");
  sum += s.removedMm3;
  if (std::abs(s.cumulativeMm3 - sum) > 1e-9 * std::max(1.0, std::abs(sum))) {
    w.fail("cumulative_mm3 " + c[20] + " is not the sum of removed_mm3 (" + num(sum) + ")");
  }
  sum = s.cumulativeMm3;
  rec.steps.push_back(s);
}

void parseEvent(const Where& w, const std::vector<std::string>& c, Recording& rec) {
  if (c.size() != kEventCells) {
    w.fail("event row has " + std::to_string(c.size()) + " cells, expected " +
           std::to_string(kEventCells));
  }
  RecordedEvent e;
  const std::uint64_t step = parseCount(w, c[1], "step");
  if (step >= rec.steps.size()) w.fail("event of step " + c[1] + " before that step's row");
  if (!rec.events.empty() && step < rec.events.back().step) w.fail("events out of order");
  e.step = static_cast<std::size_t>(step);
  e.structure = decode(w, c[2]);
  if (e.structure.empty()) w.fail("event without a structure name");
  e.level = parseLevel(w, c[3]);
  e.previous = parseLevel(w, c[4]);
  e.distanceMm = parseDouble(w, c[5], "distance_mm");
  for (int j = 0; j < 3; ++j) e.burrCentre[j] = parseDouble(w, c[6 + j], "burr centre");
  rec.events.push_back(std::move(e));
}

void parseBurr(const Where& w, const std::vector<std::string>& c, Recording& rec) {
  if (c.size() != kBurrCells) {
    w.fail("burr row has " + std::to_string(c.size()) + " cells, expected " +
           std::to_string(kBurrCells));
  }
  if (rec.hasFragments) w.fail("burr row after the fragments row");
  RecordedBurr b;
  const std::uint64_t step = parseCount(w, c[1], "step");
  if (step != rec.steps.size()) {
    w.fail("burr change of step " + c[1] + " is not just before that step's row (expected " +
           std::to_string(rec.steps.size()) + ")");
  }
  b.step = static_cast<std::size_t>(step);
  b.id = decode(w, c[2]);
  b.radiusMm = parseDouble(w, c[3], "radius_mm");
  if (!(b.radiusMm > 0)) w.fail("radius_mm must be > 0");
  b.specificEnergyJPerMm3 = parseDouble(w, c[4], "specific_energy_j_per_mm3");
  if (b.specificEnergyJPerMm3 < 0) w.fail("specific_energy_j_per_mm3 must be >= 0");
  rec.burrs.push_back(std::move(b));
}

}  // namespace

Recording readRecording(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open");
  Where w{file.string(), 0};
  std::string line;
  auto nextLine = [&]() -> bool {
    if (!std::getline(in, line)) return false;
    ++w.line;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  if (!nextLine()) throw InputError(file.string() + ": empty file, not a TetDrill recording");
  const std::string magic = std::string(kMagic) + " ";
  if (line.rfind(magic, 0) != 0) w.fail("not a TetDrill recording (no 'TETDRILL-RECORDING 1')");
  const std::string ver = line.substr(magic.size());
  const std::uint64_t version = parseCount(w, ver, "version");
  if (version != static_cast<std::uint64_t>(kRecordingVersion)) {
    w.fail("recording version " + ver + " (this TetDrill reads version " +
           std::to_string(kRecordingVersion) + ")");
  }
  Recording rec;
  std::set<std::string> seen;
  bool headerDone = false;
  while (nextLine()) {
    if (line == "end_header") {
      headerDone = true;
      break;
    }
    const std::size_t colon = line.find(": ");
    std::string key = colon == std::string::npos ? line : line.substr(0, colon);
    const bool keyOk =
        !key.empty() && key.size() <= 64 &&
        key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
    if (colon == std::string::npos || !keyOk) w.fail("header line is not 'key: value'");
    const std::string value = decode(w, line.substr(colon + 2));
    if (key != "structure" && !seen.insert(key).second) w.fail("header key '" + key + "' twice");
    if (knownKeys().count(key) != 0) {
      applyKey(w, rec.header, key, value);
    } else {
      rec.header.extra.emplace_back(key, value);
    }
  }
  if (!headerDone) w.fail("truncated: the header has no 'end_header' line");
  for (const char* key :
       {"source", "mesh", "mesh_root_tets", "mesh_volume_mm3", "dmax", "burr_radius_mm"}) {
    if (seen.count(key) == 0) w.fail(std::string("header lacks '") + key + "'");
  }
  double sum = 0.0;
  bool ended = false;
  while (nextLine()) {
    const std::vector<std::string> c = csv::splitLine(line);
    if (c.empty()) continue;
    if (ended) w.fail("text after the 'end' line");
    if (c[0] == "S") {
      parseStep(w, c, rec, sum);
    } else if (c[0] == "E") {
      parseEvent(w, c, rec);
    } else if (c[0] == "B") {
      parseBurr(w, c, rec);
    } else if (c[0] == "F") {
      if (c.size() != 2) w.fail("fragments row is not 'F,removed_mm3'");
      if (rec.hasFragments) w.fail("second fragments row");
      rec.fragmentsRemovedMm3 = parseDouble(w, c[1], "removed_mm3");
      if (rec.fragmentsRemovedMm3 < 0) w.fail("removed_mm3 must be >= 0");
      rec.hasFragments = true;
    } else if (c[0] == "end") {
      if (c.size() != 3) w.fail("end row is not 'end,STEPS,EVENTS'");
      if (parseCount(w, c[1], "steps") != rec.steps.size() ||
          parseCount(w, c[2], "events") != rec.events.size()) {
        w.fail("truncated or edited: the end row counts " + c[1] + " steps and " + c[2] +
               " events, the file has " + std::to_string(rec.steps.size()) + " and " +
               std::to_string(rec.events.size()));
      }
      ended = true;
    } else {
      w.fail("unknown row kind '" + c[0].substr(0, 20) + "' (expected S, E, B, F or end)");
    }
  }
  if (in.bad()) throw InputError(file.string() + ": read error");
  if (!ended) {
    throw InputError(file.string() + ":" + std::to_string(w.line) +
                     ": truncated (no 'end' line after the last row)");
  }
  return rec;
}

}  // namespace tetdrill::core
