// SPDX-License-Identifier: AGPL-3.0-or-later
// MainWindow's session recording and replay (issue 12): every erosion step since the mesh was
// shown (mouse strokes, replayed paths, device sessions) is kept as a core::Recording, saved as a
// `.tdrec` (File ▸ Save recording…, or --export F.tdrec), and a recording reopens into the replay
// dock (timeline, play/pause, speed, jump to event), which re-applies its steps to the undrilled
// mesh exactly as they were recorded.
#include <QCheckBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QStatusBar>
#include <QTabWidget>

#include <algorithm>
#include <filesystem>

#include "tetdrill/core/error.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/replay_panel.h"
#include "tetdrill/gui/stats_panel.h"
#include "tetdrill/gui/structure_watch.h"
#include "tetdrill/haptics/step_recording.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/recorded_mesh.h"
#include "window_support.h"

namespace tetdrill::gui {

namespace {

bool isMeshFile(const QString& source) {
  const QString lower = source.toLower();
  return lower.endsWith(".vtu") || lower.endsWith(".vtk");
}

QString levelText(core::WarningLevel level) {
  return QString::fromLatin1(core::warningLevelName(level)).replace('_', ' ');
}

}  // namespace

void MainWindow::restartRecording(bool undrilled) {
  recording_ = core::Recording();
  recordable_ = undrilled;
  protectChangedWhileRecording_ = false;
  strokeStarts_.clear();
  recordStartS_ = clock_.elapsed() / 1000.0;
  recordBurrChange();  // the burr it starts with (the header's)
}

void MainWindow::beginRecordedStroke() {
  workspace_->beginStroke();
  strokeStarts_.push_back(recording_.steps.size());
}

void MainWindow::dropUndoneSteps() {
  if (strokeStarts_.empty()) return;
  recording_.steps.resize(std::min(recording_.steps.size(), strokeStarts_.back()));
  strokeStarts_.pop_back();
  // Burr changes of undone steps act from the next step (the burr stays chosen).
  for (core::RecordedBurr& b : recording_.burrs) b.step = std::min(b.step, recording_.steps.size());
  double sum = 0.0;
  for (core::RecordedStep& s : recording_.steps) s.cumulativeMm3 = (sum += s.removedMm3);
}

double MainWindow::recordingTimeS() const {
  const double t = clock_.elapsed() / 1000.0 - recordStartS_;
  return recording_.steps.empty() ? t : std::max(t, recording_.steps.back().tS);
}

void MainWindow::recordStep(const core::Capsule& burr, const core::Vec3& axis, bool spinning,
                            double removedMm3, double timeS, double budgetJ) {
  core::RecordedStep s;
  s.tS = timeS;
  s.burr = burr;
  s.axis = axis;
  s.spinning = spinning;
  s.erosion = !spinning        ? core::StepErosion::None
              : budgetJ >= 0.0 ? core::StepErosion::Budget
                               : core::StepErosion::Kinematic;
  s.energyJ = std::max(0.0, budgetJ);
  s.removedMm3 = removedMm3;
  s.cumulativeMm3 =
      (recording_.steps.empty() ? 0.0 : recording_.steps.back().cumulativeMm3) + removedMm3;
  recording_.steps.push_back(s);
}

void MainWindow::recordDeviceSteps(const std::vector<haptics::CollisionStepInfo>& steps,
                                   double startS, double forceLimitN,
                                   const core::ErosionBudget& budget) {
  recording_.header.forces = true;
  recording_.header.forceLimitN = std::max(recording_.header.forceLimitN, forceLimitN);
  recording_.header.minDensityHu = budget.minDensityHu;
  // The session's specific energy: a burr change at its first step when it is not the one in
  // force (the rack's burr gives the same, except with no burr chosen after a mouse burr).
  if (core::specificEnergyAtStep(recording_, recording_.steps.size()) !=
      budget.specificEnergyJPerMm3) {
    if (recording_.steps.empty() && recording_.burrs.empty()) {
      recording_.header.specificEnergyJPerMm3 = budget.specificEnergyJPerMm3;
    } else {
      const core::RecordedBurr* in = core::burrAtStep(recording_, recording_.steps.size());
      core::RecordedBurr b{recording_.steps.size(), in != nullptr ? in->id : recording_.header.burr,
                           burrRadius_->value(), budget.specificEnergyJPerMm3};
      if (!recording_.burrs.empty() && recording_.burrs.back().step == b.step) {
        recording_.burrs.back() = b;
      } else {
        recording_.burrs.push_back(b);
      }
    }
  }
  for (const haptics::CollisionStepInfo& c : steps) {
    core::RecordedStep s = haptics::recordedStep(c);
    s.tS = std::max(startS + c.t, recording_.steps.empty() ? 0.0 : recording_.steps.back().tS);
    s.cumulativeMm3 =
        (recording_.steps.empty() ? 0.0 : recording_.steps.back().cumulativeMm3) + c.removedMm3;
    recording_.steps.push_back(s);
  }
}

void MainWindow::saveRecording(const QString& file) {
  stopDevice();
  if (!workspace_) throw InputError(file.toStdString() + ": no drillable mesh is open to record");
  if (!recordable_)
    throw InputError(file.toStdString() +
                     ": a recording starts from a mesh's undrilled roots; this one was opened "
                     "drilled (a session; Edit ▸ Reset drilling first) or is a carved bone "
                     "(not recordable yet)");
  if (protectChangedWhileRecording_)
    throw InputError(file.toStdString() +
                     ": structure protection was switched during this recording, which would "
                     "not replay; use Edit ▸ Reset drilling and record with one setting");
  const std::filesystem::path path = file.toStdString();
  core::Recording rec = recording_;
  core::RecordingHeader& h = rec.header;
  h.source = "gui";
  const core::HierarchicalMesh& mesh = workspace_->mesh();
  h.meshRootTets = mesh.rootMesh().numTets();
  h.meshVolumeMm3 = mesh.initialVolumeMm3();
  h.dMax = mesh.params().dMax;
  h.aMinMm2 = mesh.params().aMin;
  h.burrRadiusMm = burrRadius_->value();
  h.protect = workspace_->protecting();
  if (source_ == "cube12") {
    h.mesh = "cube12";
  } else if (isMeshFile(source_)) {
    h.mesh = QFileInfo(source_).absoluteFilePath().toStdString();
  } else {
    // A CT meshed here, or a replayed mesh: write the undrilled roots beside the recording.
    const std::filesystem::path roots = path.parent_path() / (path.stem().string() + "-mesh.vtu");
    io::writeTetMeshVtu(mesh.rootMesh(), roots);
    h.mesh = roots.filename().string();
  }
  recordStructures(rec);
  core::writeRecording(path, rec);
}

void MainWindow::recordStructures(core::Recording& rec) const {
  rec.events.clear();
  if (structures_->empty() || !structureOptions_) return;
  core::RecordingHeader& h = rec.header;
  h.labelMap = structureOptions_->labelMap.toStdString();
  h.labelTable = structureOptions_->labelTable.toStdString();
  h.structureChoices.clear();
  for (const QString& c : structureOptions_->structure)
    h.structureChoices.push_back(c.toStdString());
  h.boneLabels = structureOptions_->boneLabels.toStdString();
  h.marginMm = structureOptions_->margin.toDouble();
  // The warning events of the recorded steps, measured as `tetdrill replay` measures them: one
  // fresh monitor observing every step's swept burr in order.
  core::StructureMonitor monitor(structures_->structures());
  for (std::size_t i = 0; i < rec.steps.size(); ++i) monitor.observe(i, rec.steps[i].burr);
  for (const core::WarningEvent& e : monitor.events()) {
    core::RecordedEvent r;
    r.step = e.step;
    r.structure = monitor.structures()[e.structure].name;
    r.level = e.level;
    r.previous = e.previous;
    r.distanceMm = e.distanceMm;
    r.burrCentre = e.burrCentre;
    rec.events.push_back(std::move(r));
  }
}

bool MainWindow::replaying() const { return replay_.has_value(); }

void MainWindow::openRecording(const QString& file) {
  stopDevice();
  const std::filesystem::path path = file.toStdString();
  core::Recording rec = core::readRecording(path);
  core::HierarchicalMesh mesh = render::loadRecordedMesh(path, rec.header);
  std::vector<double> times;
  times.reserve(rec.steps.size());
  for (const core::RecordedStep& s : rec.steps) times.push_back(s.tS - rec.header.startS);
  std::vector<TimelineEvent> events;
  for (const core::RecordedEvent& e : rec.events) {
    TimelineEvent te;
    te.step = e.step;
    te.timeS = times[e.step];
    te.label = e.structure + ": " + levelText(e.level).toStdString() + " (" +
               QString::number(e.distanceMm, 'f', 2).toStdString() + " mm)";
    events.push_back(std::move(te));
  }
  ReplayTimeline timeline(std::move(times), std::move(events));
  if (rec.header.burrRadiusMm > 0.0) burrRadius_->setValue(rec.header.burrRadiusMm);
  dMax_->setValue(rec.header.dMax);
  showMesh(std::move(mesh), QString::fromStdString(rec.header.mesh));
  if (!rec.header.labelMap.empty()) {
    // The recording's structures (and its protection, which the replay needs to cut the same).
    StructureOptions so;
    so.labelMap =
        QString::fromStdString(render::resolveRecorded(rec.header.labelMap, path).string());
    if (!rec.header.labelTable.empty())
      so.labelTable =
          QString::fromStdString(render::resolveRecorded(rec.header.labelTable, path).string());
    for (const std::string& c : rec.header.structureChoices)
      so.structure << QString::fromStdString(c);
    so.boneLabels = QString::fromStdString(rec.header.boneLabels);
    so.margin = QString::number(rec.header.marginMm, 'g', 17);
    loadStructures(so);
  } else if (rec.header.protect) {
    throw InputError(file.toStdString() + ": recorded with --protect but names no structures");
  }
  setProtect(rec.header.protect);
  protectChangedWhileRecording_ = false;
  replay_ = std::move(rec);
  replayApplied_ = 0;
  replayPanel_->setTimeline(std::move(timeline));
  showReplayBurr(0);
  replayDock_->show();
  replayDock_->raise();
  statusBar()->showMessage(tr("Replaying %1: %2 steps over %3 s")
                               .arg(QFileInfo(file).fileName())
                               .arg(replay_->steps.size())
                               .arg(replayPanel_->timeline().durationS(), 0, 'f', 1),
                           8000);
}

void MainWindow::applyReplaySteps(std::size_t steps) {
  if (!replay_ || !workspace_) return;
  steps = std::min(steps, replay_->steps.size());
  if (steps < replayApplied_) {
    workspace_->reset();
    replayApplied_ = 0;
  }
  const core::RecordingHeader& h = replay_->header;
  for (; replayApplied_ < steps; ++replayApplied_) {
    const core::RecordedStep& s = replay_->steps[replayApplied_];
    if (s.erosion == core::StepErosion::Kinematic) {
      lastStep_ = workspace_->drill(s.burr);
    } else if (s.erosion == core::StepErosion::Budget) {
      core::ErosionBudget budget;
      budget.energyJ = s.energyJ;
      budget.specificEnergyJPerMm3 = core::specificEnergyAtStep(*replay_, replayApplied_);
      budget.minDensityHu = h.minDensityHu;
      lastStep_ = workspace_->drill(s.burr, &budget);
    }
  }
  if (steps > 0) {
    const core::RecordedStep& s = replay_->steps[steps - 1];
    render::DrillPose pose;
    pose.center = s.burr.b;
    pose.axis = s.axis;
    pose.burrRadius = s.burr.radius;
    pose.spinning = s.spinning;
    scene_.setDrill(pose);
  } else {
    scene_.setDrillVisible(false);
  }
  showReplayBurr(steps);
  refreshPickList();
  updateStats();
  renderView();
}

void MainWindow::seekReplay(const QString& where) {
  if (!replay_) throw InputError("--replay-seek: no recording is open");
  if (where == "end") {
    replayPanel_->seekTime(replayPanel_->timeline().durationS());
    return;
  }
  bool ok = false;
  const double t = where.toDouble(&ok);
  if (!ok || t < 0.0)
    throw InputError("--replay-seek: '" + where.toStdString() +
                     "' is neither a time in seconds >= 0 nor 'end'");
  replayPanel_->seekTime(t);
}

void MainWindow::endReplay() {
  if (!replay_) return;
  // Drilling on from a replayed moment: the steps so far become this mesh's recording.
  replayPanel_->pause();
  restartRecording(true);
  recording_.header = replay_->header;
  recording_.steps.assign(replay_->steps.begin(),
                          replay_->steps.begin() + static_cast<std::ptrdiff_t>(replayApplied_));
  recording_.burrs.clear();
  for (const core::RecordedBurr& b : replay_->burrs)
    if (b.step <= replayApplied_) recording_.burrs.push_back(b);
  if (!recording_.steps.empty()) recordStartS_ -= recording_.steps.back().tS;
  replay_.reset();
  replayPanel_->clear();
}

}  // namespace tetdrill::gui
