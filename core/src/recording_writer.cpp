// SPDX-License-Identifier: AGPL-3.0-or-later
// Writes the `.tdrec` line format (doc/03-formats.md): the header, then one row per step, event
// and burr change, staged in a temporary file and renamed into place by close().
#include <cmath>
#include <cstdio>
#include <sstream>

#include "recording_format.h"
#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/recording.h"

namespace tetdrill::core {

namespace {

namespace fs = std::filesystem;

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

}  // namespace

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

}  // namespace tetdrill::core
