// SPDX-License-Identifier: AGPL-3.0-or-later
// MainWindow's construction (central tabs, menus, tool bar, docks), the scene it shows, its
// counters, undo/reset and closing. The rest of the window is in mouse_drill.cpp,
// file_actions.cpp, device_menu.cpp and automation.cpp.
#include "tetdrill/gui/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QSpinBox>
#include <QStatusBar>
#include <QTabWidget>
#include <QTimer>
#include <QToolBar>

#include <cmath>
#include <iostream>

#include "tetdrill/core/error.h"
#include "tetdrill/core/protection.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/gui/ct_panel.h"
#include "tetdrill/gui/device_drill.h"
#include "tetdrill/gui/replay_panel.h"
#include "tetdrill/gui/stats_panel.h"
#include "tetdrill/gui/structure_watch.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/surface_picker.h"
#include "tetdrill/versions.h"
#include "window_support.h"

namespace tetdrill::gui {

using detail::humanCount;

namespace {

/// While the left button is held the burr keeps cutting at this rate (mouse_drill.cpp).
constexpr int kDrillTickMs = 40;

}  // namespace

MainWindow::MainWindow(const WindowOptions& options, QWidget* parent)
    : QMainWindow(parent), options_(options) {
  setObjectName("TetDrillMainWindow");
  setAcceptDrops(true);
  resize(1280, 800);
  tabs_ = new QTabWidget(this);
  view_ = new VtkView();
  view_->setObjectName("drillView");
  view_->setRenderer(scene_.renderer());
  tabs_->addTab(view_, tr("3D drill"));
  ctPanel_ = new CtPanel(options_);
  tabs_->addTab(ctPanel_, tr("CT && segmentation"));
  setCentralWidget(tabs_);

  picker_ = std::make_unique<render::SurfacePicker>(scene_);

  buildActions();
  buildDocks();

  statusMesh_ = new QLabel(tr("No mesh"));
  statusBar()->addPermanentWidget(statusMesh_);
  buildStructures();
  statusBar()->showMessage(
      tr("Open a CT, a VTU mesh or the test cube (File menu, or drop a file)"));

  connect(view_, &VtkView::hovered, this, &MainWindow::onHover);
  connect(view_, &VtkView::leftPressed, this, &MainWindow::onLeftPressed);
  connect(view_, &VtkView::leftReleased, this, &MainWindow::onLeftReleased);
  connect(view_, &VtkView::tiltWheel, this, &MainWindow::tiltMouseDrill);
  connect(view_, &VtkView::zoomWheel, this,
          [this](double steps) { guarded(tr("Microscope"), [&] { wheelMicroscope(steps); }); });
  connect(view_, &VtkView::rendered, this, [this](double ms) {
    lastFrameMs_ = ms;
    ++renders_;
  });
  connect(view_, &VtkView::left, this, [this] {
    if (!stroking_) {
      scene_.setDrillVisible(false);
      renderView();
    }
  });
  connect(ctPanel_, &CtPanel::meshReady, this,
          [this](const QString& source, std::shared_ptr<core::TetMesh> mesh) {
            guarded(tr("Open the meshed CT"), [&] {
              core::ErosionParams p;
              p.dMax = dMax_->value();
              showMesh(core::HierarchicalMesh(std::move(*mesh), p), source);
              tabs_->setCurrentWidget(view_);
            });
          });
  connect(ctPanel_, &CtPanel::failed, this, [this](const QString& what, const QString& message) {
    showError(what, Error(message.toStdString()));
  });

  drillTimer_ = new QTimer(this);
  drillTimer_->setInterval(kDrillTickMs);
  connect(drillTimer_, &QTimer::timeout, this, &MainWindow::drillTick);
  statsTimer_ = new QTimer(this);
  statsTimer_->setInterval(250);
  connect(statsTimer_, &QTimer::timeout, this, &MainWindow::updateStats);
  statsTimer_->start();
  autosaveTimer_ = new QTimer(this);
  autosaveTimer_->setInterval(60 * 1000);
  connect(autosaveTimer_, &QTimer::timeout, this, &MainWindow::autosave);
  if (!options_.automation) autosaveTimer_->start();
  clock_.start();
  updateTitle();
}

MainWindow::~MainWindow() {
  if (device_ != nullptr) device_->stop();  // gives the mesh back before the workspace goes
  workspace_.reset();
  picker_.reset();
}

void MainWindow::buildActions() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QToolBar* tb = addToolBar(tr("Main"));
  tb->setObjectName("mainToolBar");
  tb->setMovable(false);

  QAction* open = file->addAction(tr("&Open…"), this, &MainWindow::openDialog);
  open->setShortcut(QKeySequence::Open);
  QAction* cube = file->addAction(tr("Open the paper's &cube (cube12)"), this, [this] {
    guarded(tr("Open cube12"), [&] { openInput("cube12", false); });
  });
  recentMenu_ = file->addMenu(tr("Open &recent"));
  rebuildRecentMenu();
  file->addSeparator();
  QAction* saveSession = file->addAction(tr("&Save session…"), this, [this] {
    exportDialog(tr("TetDrill session (*.tdsession)"), ".tdsession");
  });
  saveSession->setShortcut(QKeySequence::Save);
  file->addAction(tr("Save reco&rding…"), this, [this] {
    exportDialog(tr("TetDrill session recording (*.tdrec)"), core::kRecordingExtension);
  });
  file->addAction(tr("Open recording for re&play…"), this, &MainWindow::openRecordingDialog);
  file->addAction(tr("Export remaining mesh (&VTU)…"), this,
                  [this] { exportDialog(tr("VTK unstructured grid (*.vtu)"), ".vtu"); });
  file->addAction(tr("Export surface (VT&P)…"), this,
                  [this] { exportDialog(tr("VTK poly data (*.vtp)"), ".vtp"); });
  file->addAction(tr("Export surface (&STL)…"), this,
                  [this] { exportDialog(tr("STL (*.stl)"), ".stl"); });
  file->addAction(tr("Save screens&hot (PNG)…"), this,
                  [this] { exportDialog(tr("PNG image (*.png)"), ".png"); });
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  undo_ = edit->addAction(tr("&Undo last stroke"), this, &MainWindow::undoStroke);
  undo_->setShortcut(QKeySequence::Undo);
  QAction* reset = edit->addAction(tr("&Reset drilling"), this, &MainWindow::resetMesh);

  QMenu* viewMenu = menuBar()->addMenu(tr("&View"));
  navigate_ = viewMenu->addAction(tr("&Navigate with left button"));
  navigate_->setCheckable(true);
  navigate_->setShortcut(Qt::Key_N);
  connect(navigate_, &QAction::toggled, this,
          [this](bool on) { view_->setNavigateWithLeftButton(on); });
  exactFaces_ = viewMenu->addAction(tr("&Exact sub-tet faces"));
  exactFaces_->setObjectName("exactFacesAction");
  exactFaces_->setCheckable(true);
  exactFaces_->setToolTip(tr("Show the sub-tet faces of cuts as they are, not the smooth cut"));
  connect(exactFaces_, &QAction::toggled, this, &MainWindow::setExactFaces);
  viewMenu->addSeparator();
  for (const char* name : {"iso", "front", "back", "left", "right", "top", "bottom"}) {
    viewMenu->addAction(tr("Camera: %1").arg(name), this, [this, name] { setCameraPreset(name); });
  }
  buildMicroscopeMenu(viewMenu);
  buildStructureActions(file, viewMenu, saveSession);
  buildSoundAction(viewMenu);  // drill_kit.cpp

  buildDeviceMenu();

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&Controls"), this, [this] {
    QMessageBox::information(
        this, tr("Controls"),
        tr("Left button: drill where the burr touches the surface (hold to cut deeper)\n"
           "Right button or Shift+left: rotate   Middle button: pan   Wheel: zoom\n"
           "N: navigate with the left button   Ctrl+Z: undo the last stroke"));
  });
  help->addAction(tr("&About TetDrill"), this, [this] {
    QMessageBox::about(
        this, tr("About TetDrill"),
        tr("<b>TetDrill %1</b><p>Surgical bone drilling on tetrahedral meshes, after "
           "Turini, Ganovelli and Montani (2006).</p><p>Not a medical device: for "
           "training and research only.</p><p>VTK %2, Qt %3, ITK %4.</p>")
            .arg(kVersion, kVtkVersion, qVersion(), kItkVersion));
  });

  tb->addAction(open);
  tb->addAction(cube);
  tb->addSeparator();
  tb->addAction(undo_);
  tb->addAction(reset);
  tb->addAction(navigate_);
  tb->addSeparator();
  for (const char* name : {"iso", "front", "left", "top"})
    tb->addAction(QString(name), this, [this, name] { setCameraPreset(name); });
}

void MainWindow::buildDocks() {
  auto* toolDock = new QDockWidget(tr("Drill"), this);
  toolDock->setObjectName("toolDock");
  auto* tool = new QWidget();
  auto* form = new QFormLayout(tool);
  burrRadius_ = new QDoubleSpinBox();
  burrRadius_->setObjectName("burrRadius");
  burrRadius_->setRange(0.25, 10.0);
  burrRadius_->setSingleStep(0.25);
  burrRadius_->setDecimals(2);
  burrRadius_->setSuffix(" mm");
  burrRadius_->setValue(options_.burrRadiusMm);
  form->addRow(tr("Burr radius:"), burrRadius_);
  buildBurrRack(form);  // drill_kit.cpp
  spin_ = new QCheckBox(tr("Spinning (cuts)"));
  spin_->setObjectName("spin");
  spin_->setChecked(true);
  form->addRow(spin_);
  dMax_ = new QSpinBox();
  dMax_->setObjectName("dMax");
  dMax_->setRange(0, 8);
  dMax_->setValue(options_.dMax);
  dMax_->setToolTip(
      tr("Deepest subdivision level of a root tet (paper §2.1). Changing it restarts "
         "drilling."));
  auto* applyDMax = new QPushButton(tr("Apply d_max (resets)"));
  connect(applyDMax, &QPushButton::clicked, this, &MainWindow::applyDMax);
  form->addRow(tr("d_max:"), dMax_);
  form->addRow(applyDMax);
  auto* undoButton = new QPushButton(tr("Undo last stroke"));
  connect(undoButton, &QPushButton::clicked, this, &MainWindow::undoStroke);
  auto* resetButton = new QPushButton(tr("Reset"));
  connect(resetButton, &QPushButton::clicked, this, &MainWindow::resetMesh);
  form->addRow(undoButton);
  form->addRow(resetButton);
  toolDock->setWidget(tool);
  addDockWidget(Qt::RightDockWidgetArea, toolDock);

  auto* statsDock = new QDockWidget(tr("Statistics"), this);
  statsDock->setObjectName("statsDock");
  stats_ = new StatsPanel();
  statsDock->setWidget(stats_);
  addDockWidget(Qt::RightDockWidgetArea, statsDock);
  statsDock->setMinimumWidth(330);

  replayDock_ = new QDockWidget(tr("Replay"), this);
  replayDock_->setObjectName("replayDock");
  replayPanel_ = new ReplayPanel();
  replayDock_->setWidget(replayPanel_);
  addDockWidget(Qt::BottomDockWidgetArea, replayDock_);
  replayDock_->hide();
  connect(replayPanel_, &ReplayPanel::stepsWanted, this,
          [this](std::size_t steps) { applyReplaySteps(steps); });
}

bool MainWindow::meshIsItsRoots() const {
  // Recordings start from the roots as they are (a replay rebuilds them from the mesh file): not
  // a drilled session, not a carved bone.
  if (!workspace_) return false;
  const double roots = core::totalVolume(workspace_->mesh().rootMesh());
  return std::abs(workspace_->mesh().remainingVolumeMm3() - roots) <= 1e-9 * roots;
}

void MainWindow::showTab(const QString& name) {
  if (name == "3d") {
    tabs_->setCurrentWidget(view_);
  } else if (name == "ct") {
    tabs_->setCurrentWidget(ctPanel_);
  } else {
    throw InputError("--tab: '" + name.toStdString() + "' is not 3d or ct");
  }
  QApplication::processEvents();  // lay the tab out before a screenshot is taken
}

bool MainWindow::hasScene() const { return workspace_ != nullptr || surfaceOnly_; }

void MainWindow::renderView() {
  if (tabs_->currentWidget() != view_) return;
  // The drill moves without the camera: keep its handle inside the near plane.
  if (scene_.drillVisible()) render::fitClippingRange(scene_.renderer());
  view_->renderNow();
}

void MainWindow::guarded(const QString& what, const std::function<void()>& action) {
  try {
    action();
  } catch (const std::exception& e) {
    showError(what, e);
  }
}

void MainWindow::showError(const QString& what, const std::exception& e) {
  const QString message = QString::fromLocal8Bit(e.what());
  if (options_.automation) {
    std::cerr << "tetdrill-gui: error: " << message.toStdString() << "\n";
    return;
  }
  QMessageBox box(QMessageBox::Critical, tr("TetDrill"), what + tr(" failed."), QMessageBox::Ok,
                  this);
  box.setObjectName("errorDialog");
  box.setInformativeText(message);
  box.exec();
}

void MainWindow::showMesh(core::HierarchicalMesh mesh, const QString& source,
                          std::span<const core::Capsule> erodedCapsules) {
  stopDevice();
  replay_.reset();
  replayPanel_->clear();
  // Not saved in a session: every mesh shown erodes on the window's threads.
  mesh.setThreads(options_.erosionThreads > 0 ? options_.erosionThreads
                                              : core::autoErosionThreads());
  workspace_ = std::make_unique<render::DrillWorkspace>(std::move(mesh), scene_, 16,
                                                        options_.rootsPerChunk, erodedCapsules);
  restartRecording(erodedCapsules.empty() && meshIsItsRoots());
  if (protectAction_ != nullptr && protectAction_->isChecked() && !structures_->empty())
    workspace_->setProtection(std::make_shared<const core::Protection>(structures_->structures()));
  surfaceOnly_ = false;
  source_ = source;
  modified_ = false;
  refreshPickList();
  scene_.applyCamera(render::CameraPreset::kIso);
  leaveMicroscope();
  stats_->clearPlots();
  stats_->setValue("roots",
                   humanCount(static_cast<double>(workspace_->mesh().rootMesh().numTets())));
  statusBar()->showMessage(tr("Drill with the left button; right button rotates"), 8000);
  updateTitle();
  updateStats();
  renderView();
}

void MainWindow::setExactFaces(bool on) {
  if (exactFaces_->isChecked() != on) exactFaces_->setChecked(on);  // toggles back here
  if (scene_.smoothCuts() == !on) return;
  scene_.setSmoothCuts(!on);
  // Re-extract every chunk (a lent mesh is shown again when it comes back).
  if (workspace_ && !workspace_->lent()) {
    scene_.setMesh(workspace_->mesh(), options_.rootsPerChunk);
    refreshPickList();
    renderView();
  }
}

void MainWindow::showSurface(const QString& source) {
  picker_->clear();
  scene_.applyCamera(render::CameraPreset::kIso);
  leaveMicroscope();
  stats_->clearPlots();
  stats_->setValue("roots", tr("– (surface file: view only)"));
  statusBar()->showMessage(tr("%1 is a surface: it can be viewed, not drilled").arg(source), 8000);
  updateTitle();
  updateStats();
  renderView();
}

void MainWindow::updateTitle() {
  QString name = source_.isEmpty() ? tr("no mesh") : QFileInfo(source_).fileName();
  if (source_ == "cube12") name = "cube12";
  setWindowTitle(QString("%1%2 – TetDrill").arg(name, modified_ ? "*" : ""));
}

void MainWindow::updateStats() {
  if (deviceRunning()) return;  // the simulator owns the mesh: onDeviceTelemetry() reports
  if (!workspace_) {
    statusMesh_->setText(surfaceOnly_ ? tr("%1 triangles").arg(scene_.triangleCount())
                                      : tr("No mesh"));
    stats_->setValue("triangles", humanCount(static_cast<double>(scene_.triangleCount())));
    return;
  }
  const core::HierarchyStats s = workspace_->mesh().stats();
  stats_->setValue("nodes", humanCount(static_cast<double>(s.nodes)));
  stats_->setValue("faces", humanCount(static_cast<double>(s.visibleFaces)));
  stats_->setValue("triangles", humanCount(static_cast<double>(scene_.triangleCount())));
  stats_->setValue("removed", QString("%1 mm³").arg(workspace_->removedVolumeMm3(), 0, 'f', 2));
  stats_->setValue("frame", QString("%1 ms").arg(lastFrameMs_, 0, 'f', 1));
  stats_->setValue("erode", QString("%1 ms").arg(lastStep_.erodeMs, 0, 'f', 2));
  stats_->setValue("update", QString("%1 ms").arg(lastStep_.updateMs, 0, 'f', 2));
  StatsSample sample;
  sample.timeS = clock_.elapsed() / 1000.0;
  sample.nodes = static_cast<double>(s.nodes);
  sample.visibleFaces = static_cast<double>(s.visibleFaces);
  sample.frameMs = lastFrameMs_;
  sample.erodeMs = lastStep_.erodeMs;
  sample.updateMs = lastStep_.updateMs;
  stats_->addSample(sample);
  statusMesh_->setText(tr("%1 roots · %2 nodes · undo %3")
                           .arg(workspace_->mesh().rootMesh().numTets())
                           .arg(s.nodes)
                           .arg(workspace_->undoDepth()));
}

void MainWindow::setCameraPreset(const QString& name) {
  guarded(tr("Camera"), [&] {
    const render::CameraPreset preset = render::parseCameraPreset(name.toStdString(), "camera");
    if (preset == render::CameraPreset::kMicroscope) {
      setMicroscope(microscopeZoom_);
      return;
    }
    scene_.applyCamera(preset);
    leaveMicroscope();
    renderView();
  });
}

void MainWindow::undoStroke() {
  stopDevice();
  if (!workspace_) return;
  endReplay();
  if (!workspace_->undo()) {
    statusBar()->showMessage(tr("Nothing to undo"), 3000);
    return;
  }
  dropUndoneSteps();
  refreshPickList();
  modified_ = true;
  updateTitle();
  updateStats();
  renderView();
}

void MainWindow::resetMesh() {
  stopDevice();
  if (!workspace_) return;
  endReplay();
  bool done = false;
  guarded(tr("Reset drilling"), [&] {
    workspace_->reset();  // a carved bone opened drilled cannot be reset (InputError)
    done = true;
  });
  if (!done) return;
  restartRecording(meshIsItsRoots());
  refreshPickList();
  modified_ = false;
  updateTitle();
  updateStats();
  renderView();
}

void MainWindow::applyDMax() {
  stopDevice();
  if (!workspace_) return;
  guarded(tr("Change d_max"), [&] {
    core::ErosionParams p = workspace_->mesh().params();
    p.dMax = dMax_->value();
    endReplay();
    workspace_->reset(p);
    restartRecording(meshIsItsRoots());
    refreshPickList();
    updateTitle();
    updateStats();
    renderView();
  });
}

void MainWindow::closeEvent(QCloseEvent* e) {
  stopDevice();
  if (!options_.automation && modified_ && workspace_) {
    const auto answer = QMessageBox::question(
        this, tr("TetDrill"), tr("Save the drilled mesh as a session before quitting?"),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    if (answer == QMessageBox::Cancel) {
      e->ignore();
      return;
    }
    if (answer == QMessageBox::Save) {
      exportDialog(tr("TetDrill session (*.tdsession)"), ".tdsession");
      if (modified_) {
        e->ignore();
        return;
      }
    }
  }
  e->accept();
}

}  // namespace tetdrill::gui
