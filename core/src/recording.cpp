// SPDX-License-Identifier: AGPL-3.0-or-later
// The `.tdrec` line format (doc/03-formats.md). Numbers are written by std::to_chars (the
// shortest text that reads back to the same double), so a replay sees the recorded capsules and
// energies bit for bit.
#include "tetdrill/core/recording.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <istream>
#include <set>
#include <sstream>

#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/csv.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

namespace {

namespace fs = std::filesystem;

constexpr const char* kMagic = "TETDRILL-RECORDING";
constexpr const char* kUnits = "length mm, time s, force N, volume mm3, energy J";
constexpr const char* kStepColumns =
    "S,step,t_s,ax_mm,ay_mm,az_mm,bx_mm,by_mm,bz_mm,radius_mm,dx,dy,dz,spin,erode,energy_j,"
    "fx_n,fy_n,fz_n,removed_mm3,cumulative_mm3";
constexpr const char* kEventColumns =
    "E,step,structure,level,previous,distance_mm,cx_mm,cy_mm,cz_mm";
constexpr const char* kBurrColumns = "B,step,burr,radius_mm,specific_energy_j_per_mm3";
constexpr std::size_t kStepCells = 21;
constexpr std::size_t kBurrCells = 5;
constexpr std::size_t kEventCells = 9;

std::string num(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// Percent-encodes '%', CR, LF (and ',' when `comma`): header values and structure names.
std::string encode(const std::string& s, bool comma) {
  std::string out;
  for (const char c : s) {
    if (c == '%' || c == '\n' || c == '\r' || (comma && c == ',')) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", static_cast<unsigned char>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

const char* levelName(WarningLevel l) { return warningLevelName(l); }

void requireFinite(double v, const char* what) {
  if (!std::isfinite(v)) throw InputError(std::string("recording: ") + what + " is not finite");
}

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

void writeHeader(std::ostream& out, const RecordingHeader& h) {
  if (!isRecordingSource(h.source)) {
    throw InputError("recording: source '" + h.source + "' is not gui, drill or simulate");
  }
  for (const double v : {h.meshVolumeMm3, h.aMinMm2, h.minFragmentMm3, h.specificEnergyJPerMm3,
                         h.minDensityHu, h.startS, h.burrRadiusMm, h.forceLimitN, h.marginMm}) {
    requireFinite(v, "a header number");
  }
  out << kMagic << " " << kRecordingVersion << "\n";
  auto kv = [&](const char* key, const std::string& value) {
    out << key << ": " << encode(value, false) << "\n";
  };
  kv("source", h.source);
  kv("mesh", h.mesh);
  kv("mesh_root_tets", std::to_string(h.meshRootTets));
  kv("mesh_volume_mm3", num(h.meshVolumeMm3));
  kv("dmax", std::to_string(h.dMax));
  kv("amin_mm2", num(h.aMinMm2));
  kv("min_fragment_mm3", num(h.minFragmentMm3));
  kv("specific_energy_j_per_mm3", num(h.specificEnergyJPerMm3));
  kv("min_density_hu", num(h.minDensityHu));
  kv("start_s", num(h.startS));
  kv("burr_radius_mm", num(h.burrRadiusMm));
  if (!h.burr.empty()) kv("burr", h.burr);
  kv("forces", h.forces ? "1" : "0");
  kv("force_limit_n", num(h.forceLimitN));
  if (!h.labelMap.empty()) kv("structures", h.labelMap);
  if (!h.labelTable.empty()) kv("label_table", h.labelTable);
  for (const auto& s : h.structureChoices) kv("structure", s);
  if (!h.boneLabels.empty()) kv("bone_labels", h.boneLabels);
  kv("margin_mm", num(h.marginMm));
  kv("protect", h.protect ? "1" : "0");
  kv("units", kUnits);
  kv("frame", "mesh frame (LPS mm for meshes made from a CT)");
  kv("columns_s", kStepColumns);
  kv("columns_e", kEventColumns);
  kv("columns_b", kBurrColumns);
  for (const auto& [k, v] : h.extra) kv(k.c_str(), v);
  out << "end_header\n";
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

const RecordedBurr* burrAtStep(const Recording& recording, std::size_t step) {
  const RecordedBurr* found = nullptr;
  for (const RecordedBurr& b : recording.burrs) {
    if (b.step > step) break;
    found = &b;
  }
  return found;
}

std::string burrIdAtStep(const Recording& recording, std::size_t step) {
  const RecordedBurr* b = burrAtStep(recording, step);
  return b != nullptr ? b->id : recording.header.burr;
}

double specificEnergyAtStep(const Recording& recording, std::size_t step) {
  const RecordedBurr* b = burrAtStep(recording, step);
  return b != nullptr ? b->specificEnergyJPerMm3 : recording.header.specificEnergyJPerMm3;
}

bool isRecordingSource(const std::string& source) {
  return source == "gui" || source == "drill" || source == "simulate";
}

std::vector<double> sweepCapsuleTimes(const std::vector<ToolPlacement>& path, double maxSegmentMm) {
  std::vector<double> out;
  if (path.empty()) return out;
  if (path.size() == 1) return {path[0].t};
  for (std::size_t i = 1; i < path.size(); ++i) {
    // The same segment count as sweepCapsules (tool_path.cpp).
    const double len = dist(path[i].center, path[i - 1].center);
    std::size_t n = 1;
    if (maxSegmentMm > 0 && len > maxSegmentMm) {
      n = static_cast<std::size_t>(std::ceil(len / maxSegmentMm));
    }
    const double t0 = path[i - 1].t;
    const double t1 = path[i].t;
    for (std::size_t k = 0; k < n; ++k) {
      out.push_back(
          k + 1 == n ? t1 : t0 + static_cast<double>(k + 1) / static_cast<double>(n) * (t1 - t0));
    }
  }
  return out;
}

// ---- writer ----

struct RecordingWriter::Staged {
  explicit Staged(const fs::path& f) : file(f) {}
  StagedFile file;
};

RecordingWriter::RecordingWriter(const fs::path& file, const RecordingHeader& header)
    : staged_(std::make_unique<Staged>(file)) {
  std::ostringstream head;
  writeHeader(head, header);  // validates before anything is created
  out_.open(staged_->file.temp(), std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError(file.string() + ": cannot write");
  out_ << head.str();
  if (!out_) throw InputError(file.string() + ": cannot write");
}

RecordingWriter::~RecordingWriter() {
  if (!closed_) {
    out_.close();
    staged_->file.discard();
  }
}

const fs::path& RecordingWriter::file() const { return staged_->file.final(); }

void RecordingWriter::checkOpen() const {
  if (closed_) throw InputError(file().string() + ": recording already closed");
}

void RecordingWriter::step(const RecordedStep& s) {
  checkOpen();
  if (fragments_) throw InputError(file().string() + ": step after the fragments row");
  const double values[] = {s.tS,        s.burr.a[0], s.burr.a[1], s.burr.a[2],
                           s.burr.b[0], s.burr.b[1], s.burr.b[2], s.burr.radius,
                           s.axis[0],   s.axis[1],   s.axis[2],   s.energyJ,
                           s.forceN[0], s.forceN[1], s.forceN[2], s.removedMm3};
  for (const double v : values) requireFinite(v, "a step value");
  if (steps_ > 0 && s.tS < lastT_) throw InputError(file().string() + ": time goes backwards");
  if (!(s.burr.radius > 0) || s.removedMm3 < 0 || s.energyJ < 0) {
    throw InputError(file().string() + ": step with radius <= 0 or negative volume/energy");
  }
  cumulative_ += s.removedMm3;
  std::string line = "S," + std::to_string(steps_);
  for (std::size_t i = 0; i < 11; ++i) line += "," + num(values[i]);
  line += s.spinning ? ",1" : ",0";
  line += "," + std::to_string(static_cast<int>(s.erosion));
  for (std::size_t i = 11; i < 16; ++i) line += "," + num(values[i]);
  line += "," + num(cumulative_) + "\n";
  out_ << line;
  lastT_ = s.tS;
  ++steps_;
}

void RecordingWriter::event(const RecordedEvent& e) {
  checkOpen();
  if (e.step >= steps_) {
    throw InputError(file().string() + ": event of step " + std::to_string(e.step) +
                     " before that step");
  }
  requireFinite(e.distanceMm, "an event distance");
  for (const double v : e.burrCentre) requireFinite(v, "an event position");
  if (e.structure.empty()) throw InputError(file().string() + ": event without a structure");
  out_ << "E," << e.step << "," << encode(e.structure, true) << "," << levelName(e.level) << ","
       << levelName(e.previous) << "," << num(e.distanceMm) << "," << num(e.burrCentre[0]) << ","
       << num(e.burrCentre[1]) << "," << num(e.burrCentre[2]) << "\n";
  ++events_;
}

void RecordingWriter::burr(const RecordedBurr& b) {
  checkOpen();
  if (fragments_) throw InputError(file().string() + ": burr change after the fragments row");
  if (b.step != steps_) {
    throw InputError(file().string() + ": burr change of step " + std::to_string(b.step) +
                     " written before step " + std::to_string(steps_));
  }
  requireFinite(b.radiusMm, "a burr radius");
  requireFinite(b.specificEnergyJPerMm3, "a burr's specific energy");
  if (!(b.radiusMm > 0) || b.specificEnergyJPerMm3 < 0) {
    throw InputError(file().string() + ": burr change with radius <= 0 or negative energy");
  }
  out_ << "B," << b.step << "," << encode(b.id, true) << "," << num(b.radiusMm) << ","
       << num(b.specificEnergyJPerMm3) << "\n";
}

void RecordingWriter::fragments(double removedMm3) {
  checkOpen();
  if (fragments_) throw InputError(file().string() + ": fragments recorded twice");
  requireFinite(removedMm3, "the fragment volume");
  if (removedMm3 < 0) throw InputError(file().string() + ": negative fragment volume");
  out_ << "F," << num(removedMm3) << "\n";
  fragments_ = true;
}

void RecordingWriter::close() {
  checkOpen();
  out_ << "end," << steps_ << "," << events_ << "\n";
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  closed_ = true;
  if (!ok || out_.fail()) {
    staged_->file.discard();
    throw InputError(file().string() + ": cannot write");
  }
  staged_->file.commit();
}

void writeRecording(const fs::path& file, const Recording& rec) {
  RecordingWriter w(file, rec.header);
  std::size_t e = 0;
  std::size_t b = 0;
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    while (b < rec.burrs.size() && rec.burrs[b].step <= i) {
      RecordedBurr change = rec.burrs[b++];
      change.step = i;  // a change recorded between steps acts from the next one
      w.burr(change);
    }
    w.step(rec.steps[i]);
    while (e < rec.events.size() && rec.events[e].step <= i) w.event(rec.events[e++]);
  }
  if (e < rec.events.size()) {
    throw InputError(file.string() + ": event of step " + std::to_string(rec.events[e].step) +
                     " beyond the last step");
  }
  for (; b < rec.burrs.size(); ++b) {
    RecordedBurr change = rec.burrs[b];
    change.step = rec.steps.size();
    w.burr(change);
  }
  if (rec.hasFragments) w.fragments(rec.fragmentsRemovedMm3);
  w.close();
}

// ---- reader ----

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
