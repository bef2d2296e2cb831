// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/structure_watch.h"

#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QObject>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tetdrill/core/error.h"

namespace tetdrill::gui {

namespace {

std::vector<std::int32_t> parseLabelList(const QString& text, const char* option) {
  std::vector<std::int32_t> out;
  if (text.isEmpty()) return out;
  for (const QString& item : text.split(',')) {
    bool ok = false;
    const qlonglong v = item.trimmed().toLongLong(&ok);
    if (!ok || v <= 0 || v > 0x7fffffff) {
      throw InputError(std::string(option) + ": '" + item.toStdString() + "' in '" +
                       text.toStdString() + "' is not a label > 0");
    }
    out.push_back(static_cast<std::int32_t>(v));
  }
  return out;
}

QJsonArray vec(const core::Vec3& v) { return {v[0], v[1], v[2]}; }

}  // namespace

io::StructureInputs parseStructureOptions(const StructureOptions& o) {
  io::StructureInputs in;
  const bool any = !o.labelTable.isEmpty() || !o.structure.isEmpty() || !o.boneLabels.isEmpty();
  if (o.labelMap.isEmpty()) {
    if (any) {
      throw InputError("--label-table/--structure/--bone-labels need --structures LABELMAP");
    }
    return in;
  }
  if (!QFileInfo(o.labelMap).isFile()) {
    throw InputError("--structures: '" + o.labelMap.toStdString() + "' not found");
  }
  in.labelMap = o.labelMap.toStdString();
  if (!o.labelTable.isEmpty()) {
    if (!QFileInfo(o.labelTable).isFile()) {
      throw InputError("--label-table: '" + o.labelTable.toStdString() + "' not found");
    }
    in.labelTable = o.labelTable.toStdString();
  }
  for (const QString& s : o.structure) {
    in.choices.push_back(io::parseStructureChoice(s.trimmed().toStdString()));
  }
  in.boneLabels = parseLabelList(o.boneLabels, "--bone-labels");
  bool ok = false;
  in.marginMm = o.margin.trimmed().toDouble(&ok);
  if (!ok || !std::isfinite(in.marginMm) || in.marginMm <= 0.0) {
    throw InputError("--margin: '" + o.margin.toStdString() + "' is not a distance > 0 mm");
  }
  return in;
}

StructureSet loadStructureSet(const io::StructureInputs& in, int trianglesPerStructure) {
  if (!(in.marginMm > 0.0) || !std::isfinite(in.marginMm)) {
    throw InputError("--margin: must be > 0 mm");
  }
  StructureSet set;
  set.file = in.labelMap.string();
  const io::LabelVolume labels = io::loadLabelVolume(in.labelMap);
  io::LabelTable table;
  if (!in.labelTable.empty()) table = io::readLabelTable(in.labelTable);
  const std::vector<io::StructureSpec> specs = io::chooseStructures(
      labels, in.labelTable.empty() ? nullptr : &table, in.choices, in.boneLabels);
  io::DistanceFieldParams fieldParams;  // as io::loadStructures: padded beyond every warning
  fieldParams.paddingMm = std::max(fieldParams.paddingMm, 4.0 * in.marginMm);
  io::MeshingParams meshParams;
  meshParams.targetTriangles = std::max(100, trianglesPerStructure);
  for (const io::StructureSpec& s : specs) {
    if (s.bone) continue;
    core::Structure st;
    st.name = s.segment.name;
    st.label = s.segment.label;
    st.rgb = s.segment.rgb;
    st.marginMm = in.marginMm;
    st.field = io::structureDistanceField(labels, s.segment, fieldParams);
    render::StructureSurface surface;
    surface.name = st.name;
    surface.rgb = st.rgb;
    surface.surface = io::structureSurface(labels, s.segment, meshParams);
    set.structures.push_back(std::move(st));
    set.surfaces.push_back(std::move(surface));
  }
  if (set.structures.empty()) {
    throw InputError(set.file + ": every chosen label is a bone label; no structure at risk left");
  }
  set.notes = labels.notes;
  return set;
}

StructureReading mostSevere(const std::vector<core::Structure>& structures,
                            const std::vector<core::BurrDistance>& distances) {
  StructureReading r;
  for (std::size_t i = 0; i < structures.size() && i < distances.size(); ++i) {
    const double d = distances[i].distanceMm;
    const core::WarningLevel level = core::classifyDistance(d, structures[i].marginMm);
    if (r.structure < 0 || level > r.level || (level == r.level && d < r.distanceMm)) {
      r.structure = static_cast<int>(i);
      r.distanceMm = d;
      r.level = level;
    }
  }
  return r;
}

QString levelLabel(core::WarningLevel level) {
  switch (level) {
    case core::WarningLevel::Clear:
      return QObject::tr("Clear");
    case core::WarningLevel::Approaching:
      return QObject::tr("Approaching");
    case core::WarningLevel::InsideMargin:
      return QObject::tr("Inside margin");
    case core::WarningLevel::Touching:
      return QObject::tr("Touching");
  }
  return {};
}

QString warningText(const QString& name, double distanceMm, core::WarningLevel level) {
  return QString("%1 %2 mm — %3")
      .arg(name)
      .arg(distanceMm, 0, 'f', 2)
      .arg(levelLabel(level).toLower());
}

StructureWatch::StructureWatch(vtkRenderer* boneRenderer) : actors_(boneRenderer) {}
StructureWatch::~StructureWatch() = default;

vtkRenderer* StructureWatch::overlay() const { return actors_.overlay(); }

void StructureWatch::clear() {
  actors_.clear();
  monitor_.reset();
  shared_.reset();
  distances_.clear();
  sequence_.clear();
  last_ = {};
  steps_ = 0;
  file_.clear();
}

void StructureWatch::load(StructureSet set) {
  clear();
  actors_.setStructures(set.surfaces);
  monitor_.emplace(set.structures);
  shared_ = std::make_shared<const core::StructureMonitor>(std::move(set.structures));
  distances_.assign(monitor_->structures().size(), core::BurrDistance{});
  file_ = set.file;
}

const std::vector<core::Structure>& StructureWatch::structures() const {
  static const std::vector<core::Structure> none;
  return monitor_ ? monitor_->structures() : none;
}

StructureReading StructureWatch::measureEnd(const core::Capsule& burr) {
  core::Capsule end = burr;
  end.a = burr.b;
  monitor_->measure(end, distances_);
  last_ = mostSevere(monitor_->structures(), distances_);
  for (std::size_t i = 0; i < distances_.size(); ++i) {
    actors_.setLevel(
        i, core::classifyDistance(distances_[i].distanceMm, monitor_->structures()[i].marginMm));
  }
  return last_;
}

StructureReading StructureWatch::show(const core::Capsule& burr) {
  if (!monitor_) return {};
  return measureEnd(burr);
}

StructureReading StructureWatch::observe(const core::Capsule& burr) {
  if (!monitor_) return {};
  monitor_->observe(steps_++, burr);
  const StructureReading r = measureEnd(burr);
  if (sequence_.empty() || sequence_.back() != r.level) sequence_.push_back(r.level);
  return r;
}

QString StructureWatch::json() const {
  QJsonObject j;
  j["frame"] = "LPS";
  j["distance"] = "burr surface to structure, mm";
  j["label_map"] = QFileInfo(QString::fromStdString(file_)).fileName();  // no folders in reports
  j["steps"] = static_cast<qint64>(steps_);
  QJsonArray list;
  if (monitor_) {
    for (std::size_t i = 0; i < monitor_->structures().size(); ++i) {
      const core::Structure& s = monitor_->structures()[i];
      const core::ClosestApproach& c = monitor_->closest()[i];
      QJsonObject e;
      e["name"] = QString::fromStdString(s.name);
      e["label"] = s.label;
      e["rgb"] = QJsonArray{s.rgb[0], s.rgb[1], s.rgb[2]};
      e["margin_mm"] = s.marginMm;
      e["visible"] = actors_.visible(i);
      if (std::isfinite(distances_[i].distanceMm)) e["current_mm"] = distances_[i].distanceMm;
      if (c.measured) {
        QJsonObject ca;
        ca["distance_mm"] = c.distanceMm;
        ca["step"] = static_cast<qint64>(c.step);
        ca["burr_centre_mm"] = vec(c.burrCentre);
        ca["closest_point_mm"] = vec(c.closestPoint);
        ca["level"] = core::warningLevelName(core::classifyDistance(c.distanceMm, s.marginMm));
        e["closest_approach"] = ca;
      }
      list.append(e);
    }
  }
  j["structures"] = list;
  QJsonArray events;
  if (monitor_) {
    for (const core::WarningEvent& ev : monitor_->events()) {
      QJsonObject e;
      e["step"] = static_cast<qint64>(ev.step);
      e["structure"] = QString::fromStdString(monitor_->structures()[ev.structure].name);
      e["level"] = core::warningLevelName(ev.level);
      e["previous"] = core::warningLevelName(ev.previous);
      e["distance_mm"] = ev.distanceMm;
      e["burr_centre_mm"] = vec(ev.burrCentre);
      events.append(e);
    }
  }
  j["warning_events"] = events;
  QJsonArray seq;
  for (core::WarningLevel l : sequence_) seq.append(core::warningLevelName(l));
  j["level_sequence"] = seq;
  return QString::fromUtf8(QJsonDocument(j).toJson(QJsonDocument::Compact));
}

}  // namespace tetdrill::gui
