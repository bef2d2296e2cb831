// SPDX-License-Identifier: AGPL-3.0-or-later
// MainWindow's structures at risk (issue 12 part 3): File > Load structures…, the Structures
// dock, the highlight and status-bar warning at every drilling step (mouse, --drill, device) and
// the optional audible cue (View menu).
#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QLabel>
#include <QMenu>
#include <QStatusBar>

#include <iostream>

#include "tetdrill/core/error.h"
#include "tetdrill/core/protection.h"
#include "tetdrill/gui/audio_cue.h"
#include "tetdrill/gui/device_drill.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/structure_dialog.h"
#include "tetdrill/gui/structure_watch.h"
#include "tetdrill/gui/structures_panel.h"
#include "tetdrill/gui/vtk_view.h"

namespace tetdrill::gui {

namespace {

/// Status-bar colours of the levels (background, text).
QString levelStyle(core::WarningLevel level) {
  switch (level) {
    case core::WarningLevel::Clear:
      return "QLabel { padding: 0 6px; }";
    case core::WarningLevel::Approaching:
      return "QLabel { padding: 0 6px; background: #8a6d00; color: white; }";
    case core::WarningLevel::InsideMargin:
      return "QLabel { padding: 0 6px; background: #b35400; color: white; font-weight: bold; }";
    case core::WarningLevel::Touching:
      return "QLabel { padding: 0 6px; background: #c00000; color: white; font-weight: bold; }";
  }
  return {};
}

}  // namespace

void MainWindow::buildStructures() {
  structures_ = std::make_unique<StructureWatch>(scene_.renderer());
  view_->setRenderer(structures_->overlay());

  auto* dock = new QDockWidget(tr("Structures at risk"), this);
  dock->setObjectName("structuresDock");
  structuresPanel_ = new StructuresPanel();
  dock->setWidget(structuresPanel_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  // A tab beside the statistics (a third dock in the column would squeeze both); loading
  // structures brings it to the front.
  if (auto* stats = findChild<QDockWidget*>("statsDock")) {
    tabifyDockWidget(stats, dock);
    stats->raise();
  }
  connect(structuresPanel_, &StructuresPanel::visibilityToggled, this, [this](int i, bool on) {
    structures_->actors().setVisible(static_cast<std::size_t>(i), on);
    renderView();
  });

  statusStructure_ = new QLabel();
  statusStructure_->setObjectName("structureStatus");
  statusStructure_->hide();
  statusBar()->insertPermanentWidget(0, statusStructure_);

  cue_ = new AudioCue(this);
  connect(cue_, &AudioCue::unavailable, this, [this](const QString& why) {
    const QSignalBlocker block(cueAction_);
    cueAction_->setChecked(false);
    statusBar()->showMessage(why, 10000);
    if (options_.automation) std::cerr << "tetdrill-gui: note: " << why.toStdString() << "\n";
  });
}

void MainWindow::buildStructureActions(QMenu* file, QMenu* view, QAction* before) {
  QAction* load = new QAction(tr("Load &structures…"), this);
  load->setToolTip(tr("A label map beside the CT: structures at risk with distance warnings"));
  connect(load, &QAction::triggered, this, &MainWindow::structuresDialog);
  file->insertAction(before, load);
  file->insertSeparator(before);
  view->addSeparator();
  cueAction_ = view->addAction(tr("&Audible structure warning"));
  cueAction_->setObjectName("audioCueAction");
  cueAction_->setCheckable(true);
  cueAction_->setChecked(false);
  connect(cueAction_, &QAction::toggled, this, [this](bool on) { setAudioCue(on); });
  protectAction_ = view->addAction(tr("&Protect structures (safe planning)"));
  protectAction_->setObjectName("protectAction");
  protectAction_->setCheckable(true);
  protectAction_->setToolTip(
      tr("Sub-tets within a structure's margin cannot be drilled (tetdrill drill --protect)"));
  connect(protectAction_, &QAction::toggled, this,
          [this](bool on) { guarded(tr("Protect structures"), [&] { setProtect(on); }); });
}

void MainWindow::setProtect(bool on) {
  const QSignalBlocker block(protectAction_);
  if (on && structures_->empty()) {
    protectAction_->setChecked(false);
    throw InputError(
        "--protect: load structures first (--structures LABELS, File ▸ Load "
        "structures…)");
  }
  protectAction_->setChecked(on);
  if (!recording_.steps.empty()) protectChangedWhileRecording_ = true;
  if (workspace_ && !deviceRunning())
    workspace_->setProtection(
        on ? std::make_shared<const core::Protection>(structures_->structures()) : nullptr);
  statusBar()->showMessage(on ? tr("Structures protected: their margins cannot be drilled")
                              : tr("Structure protection off"),
                           5000);
}

void MainWindow::setAudioCue(bool on) {
  const bool now = cue_->setEnabled(on);
  const QSignalBlocker block(cueAction_);
  cueAction_->setChecked(now);
  if (now) cue_->setLevel(structures_->last().level);
}

void MainWindow::structuresDialog() {
  StructureDialog dialog(this);
  if (dialog.exec() != QDialog::Accepted) return;
  const StructureOptions o = dialog.options();
  guarded(tr("Load structures from %1").arg(QFileInfo(o.labelMap).fileName()),
          [&] { loadStructures(o); });
}

void MainWindow::loadStructures(const StructureOptions& options) {
  stopDevice();
  const io::StructureInputs inputs = parseStructureOptions(options);
  if (inputs.labelMap.empty()) throw InputError("Load structures: no label map given");
  QApplication::setOverrideCursor(Qt::WaitCursor);
  struct Restore {
    ~Restore() { QApplication::restoreOverrideCursor(); }
  } restore;
  StructureSet set = loadStructureSet(inputs);
  for (const std::string& note : set.notes) {
    if (options_.automation) std::cerr << "tetdrill-gui: note: " << note << "\n";
  }
  structures_->load(std::move(set));
  if (protectAction_->isChecked()) setProtect(true);  // the new structures' margins
  structureOptions_ = std::make_unique<StructureOptions>(options);
  structureOptions_->labelMap = QFileInfo(options.labelMap).absoluteFilePath();
  if (!options.labelTable.isEmpty())
    structureOptions_->labelTable = QFileInfo(options.labelTable).absoluteFilePath();
  structuresPanel_->setStructures(structures_->structures(), options.labelMap);
  if (auto* dock = findChild<QDockWidget*>("structuresDock")) dock->raise();
  statusStructure_->hide();
  statusBar()->showMessage(tr("%n structure(s) at risk from %1", nullptr,
                              static_cast<int>(structures_->structures().size()))
                               .arg(QFileInfo(options.labelMap).fileName()),
                           8000);
  renderView();
}

namespace {

void showReading(QLabel* label, const StructureWatch& w, const StructureReading& r) {
  if (r.structure < 0) {
    label->hide();
    return;
  }
  const auto& s = w.structures()[static_cast<std::size_t>(r.structure)];
  label->setText(warningText(QString::fromStdString(s.name), r.distanceMm, r.level));
  label->setStyleSheet(levelStyle(r.level));
  label->show();
}

}  // namespace

void MainWindow::observeStructures(const core::Capsule& burr) {
  if (structures_->empty()) return;
  const StructureReading r = structures_->observe(burr);
  showReading(statusStructure_, *structures_, r);
  structuresPanel_->setReadings(structures_->distances(), structures_->structures());
  cue_->setLevel(r.level);
}

void MainWindow::showStructuresAt(const core::Vec3& centre) {
  if (structures_->empty()) return;
  core::Capsule c;
  c.a = c.b = centre;
  c.radius = burrRadius_->value();
  const StructureReading r = structures_->show(c);
  showReading(statusStructure_, *structures_, r);
  structuresPanel_->setReadings(structures_->distances(), structures_->structures());
  cue_->setLevel(r.level);
}

void MainWindow::drainDeviceBurrSteps() {
  if (structures_->empty()) return;
  core::Capsule c;
  bool any = false;
  while (device_->popBurrStep(c)) {
    structures_->observe(c);
    any = true;
  }
  if (!any) return;
  showReading(statusStructure_, *structures_, structures_->last());
  structuresPanel_->setReadings(structures_->distances(), structures_->structures());
  cue_->setLevel(structures_->last().level);
}

QString MainWindow::structuresJson() const {
  return structures_->empty() ? QString() : structures_->json();
}

}  // namespace tetdrill::gui
