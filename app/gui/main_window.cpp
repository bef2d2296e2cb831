// SPDX-License-Identifier: AGPL-3.0-or-later
#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSpinBox>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTabWidget>
#include <QThread>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <QWindow>

#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkPolyData.h>
#include <vtkProp.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>

#include "ct_panel.h"
#include "device_drill.h"
#include "stats_panel.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/haptics/device_factory.h"
#include "tetdrill/haptics/hid.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/session.h"
#include "tetdrill/versions.h"
#include "vtk_view.h"

namespace tetdrill::gui {

namespace {

constexpr int kMaxRecent = 8;
/// While the left button is held the burr keeps cutting at this rate (Hz)...
constexpr int kDrillTickMs = 40;
/// ...sinking this fraction of its radius into the surface under the cursor per tick.
constexpr double kBiteFraction = 0.35;

core::Vec3 sub(const core::Vec3& a, const core::Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double dot(const core::Vec3& a, const core::Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
core::Vec3 normalized(core::Vec3 v) {
  const double l = std::sqrt(dot(v, v));
  if (l > 1e-12)
    for (double& x : v) x /= l;
  return v;
}

bool isCtPath(const QString& input) {
  const QFileInfo fi(input);
  if (fi.isDir()) return true;
  const QString n = fi.fileName().toLower();
  for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".dcm"})
    if (n.endsWith(ext)) return true;
  return false;
}

QString humanCount(double v) { return QLocale().toString(static_cast<qlonglong>(std::llround(v))); }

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

  picker_ = vtkCellPicker::New();
  picker_->SetTolerance(0.0005);
  picker_->PickFromListOn();

  buildActions();
  buildDocks();

  statusMesh_ = new QLabel(tr("No mesh"));
  statusBar()->addPermanentWidget(statusMesh_);
  statusBar()->showMessage(
      tr("Open a CT, a VTU mesh or the test cube (File menu, or drop a file)"));

  connect(view_, &VtkView::hovered, this, &MainWindow::onHover);
  connect(view_, &VtkView::leftPressed, this, &MainWindow::onLeftPressed);
  connect(view_, &VtkView::leftReleased, this, &MainWindow::onLeftReleased);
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
  picker_->Delete();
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
  viewMenu->addSeparator();
  for (const char* name : {"iso", "front", "back", "left", "right", "top", "bottom"}) {
    viewMenu->addAction(tr("Camera: %1").arg(name), this, [this, name] { setCameraPreset(name); });
  }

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
}

bool MainWindow::hasScene() const { return workspace_ != nullptr || surfaceOnly_; }

void MainWindow::renderView() {
  if (tabs_->currentWidget() == view_) view_->renderNow();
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

void MainWindow::openDialog() {
  QSettings settings;
  const QString dir = settings.value("lastDir", QDir::homePath()).toString();
  const QString file = QFileDialog::getOpenFileName(
      this, tr("Open CT, mesh or session"), dir,
      tr("All supported (*.vtu *.vtk *.vtp *.tdsession *.nii *.nii.gz *.nrrd *.nhdr *.mha *.mhd "
         "*.dcm);;Meshes (*.vtu *.vtk);;Surfaces (*.vtp);;Sessions (*.tdsession);;CT (*.nii "
         "*.nii.gz *.nrrd *.nhdr *.mha *.mhd *.dcm);;All files (*)"));
  if (file.isEmpty()) return;
  settings.setValue("lastDir", QFileInfo(file).absolutePath());
  guarded(tr("Open %1").arg(QFileInfo(file).fileName()), [&] { openInput(file, false); });
}

void MainWindow::openInput(const QString& input, bool meshNow) {
  stopDevice();
  QApplication::setOverrideCursor(Qt::WaitCursor);
  struct Restore {
    ~Restore() { QApplication::restoreOverrideCursor(); }
  } restore;
  if (input != "cube12" && isCtPath(input)) {
    ctPanel_->openVolume(input);
    addRecent(input);
    tabs_->setCurrentWidget(ctPanel_);
    if (meshNow) {
      core::ErosionParams p;
      p.dMax = dMax_->value();
      core::TetMesh mesh = ctPanel_->meshNow();
      showMesh(core::HierarchicalMesh(std::move(mesh), p), input);
      tabs_->setCurrentWidget(view_);
    }
    return;
  }
  core::ErosionParams p;
  p.dMax = dMax_->value();
  render::SceneInput in = render::loadSceneInput(input.toStdString(), p);
  if (in.mesh) {
    const bool session = in.fromSession;
    if (session) {
      burrRadius_->setValue(in.settings.burrRadiusMm);
      spin_->setChecked(in.settings.spinning);
      dMax_->setValue(in.mesh->params().dMax);
    }
    showMesh(std::move(*in.mesh), input, in.erodedCapsules);
    if (session) setCameraPreset(QString::fromStdString(in.settings.camera));
  } else {
    workspace_.reset();
    scene_.setStaticSurface(in.surface);
    surfaceOnly_ = true;
    source_ = input;
    showSurface(input);
  }
  if (input != "cube12") addRecent(input);
  tabs_->setCurrentWidget(view_);
}

void MainWindow::showMesh(core::HierarchicalMesh mesh, const QString& source,
                          std::span<const core::Capsule> erodedCapsules) {
  stopDevice();
  workspace_ = std::make_unique<render::DrillWorkspace>(std::move(mesh), scene_, 16,
                                                        options_.rootsPerChunk, erodedCapsules);
  surfaceOnly_ = false;
  source_ = source;
  modified_ = false;
  refreshPickList();
  scene_.applyCamera(render::CameraPreset::kIso);
  stats_->clearPlots();
  stats_->setValue("roots",
                   humanCount(static_cast<double>(workspace_->mesh().rootMesh().numTets())));
  statusBar()->showMessage(tr("Drill with the left button; right button rotates"), 8000);
  updateTitle();
  updateStats();
  renderView();
}

void MainWindow::showSurface(const QString& source) {
  picker_->InitializePickList();
  scene_.applyCamera(render::CameraPreset::kIso);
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
    scene_.applyCamera(render::parseCameraPreset(name.toStdString(), "camera"));
    renderView();
  });
}

// ---- drilling with the mouse --------------------------------------------------------------------

void MainWindow::refreshPickList() {
  picker_->InitializePickList();
  if (!workspace_) return;
  for (vtkProp* p : scene_.surfaceProps()) picker_->AddPickList(p);
  pickCount_ = scene_.surfaceProps().size();
}

bool MainWindow::pickSurface(QPointF display, core::Vec3& point, core::Vec3& normal) {
  if (!workspace_) return false;
  // Chunk splits add surface actors (undo, reset and d_max refresh the list themselves).
  if (scene_.surfaceProps().size() != pickCount_) refreshPickList();
  if (picker_->Pick(display.x(), display.y(), 0.0, scene_.renderer()) == 0) return false;
  double p[3], n[3];
  picker_->GetPickPosition(p);
  picker_->GetPickNormal(n);
  point = {p[0], p[1], p[2]};
  normal = normalized({n[0], n[1], n[2]});
  // Face the normal towards the viewer (a picked back side would push the burr inwards).
  double cam[3];
  scene_.renderer()->GetActiveCamera()->GetPosition(cam);
  if (dot(normal, sub({cam[0], cam[1], cam[2]}, point)) < 0.0)
    for (double& x : normal) x = -x;
  return true;
}

core::Vec3 MainWindow::handleAxis(const core::Vec3& normal) const {
  // Like a handpiece held from above and slightly in front: up the screen, out of the surface
  // and a little towards the viewer, so that shaft and handle are seen from the side.
  vtkCamera* cam = scene_.renderer()->GetActiveCamera();
  double up[3], dir[3];
  cam->GetViewUp(up);
  cam->GetDirectionOfProjection(dir);
  return normalized({0.5 * normal[0] + 0.8 * up[0] - 0.3 * dir[0],
                     0.5 * normal[1] + 0.8 * up[1] - 0.3 * dir[1],
                     0.5 * normal[2] + 0.8 * up[2] - 0.3 * dir[2]});
}

void MainWindow::placeDrill(const core::Vec3& point, const core::Vec3& normal, bool drilling) {
  const double r = burrRadius_->value();
  // Resting on the surface, or sunk kBiteFraction of the radius into it when cutting.
  const double lift = drilling ? (1.0 - kBiteFraction) * r : r;
  render::DrillPose pose;
  pose.center = {point[0] + lift * normal[0], point[1] + lift * normal[1],
                 point[2] + lift * normal[2]};
  pose.axis = handleAxis(normal);
  pose.burrRadius = r;
  pose.spinning = spin_->isChecked() && drilling;
  if (pose.spinning) spinAngle_ = std::fmod(spinAngle_ + 47.0, 360.0);
  pose.spinAngleDeg = spinAngle_;
  scene_.setDrill(pose);
  if (drilling && spin_->isChecked()) drillTo(pose.center);
}

void MainWindow::drillTo(const core::Vec3& center) {
  core::Capsule c;
  c.a = lastCenter_.value_or(center);
  c.b = center;
  c.radius = burrRadius_->value();
  lastCenter_ = center;
  lastStep_ = workspace_->drill(c);
  if (lastStep_.changedRoots > 0) {
    modified_ = true;
    // New chunks may have appeared? No: chunks are fixed per mesh; their actors stay pickable.
  }
}

void MainWindow::onHover(QPointF display, bool leftDown) {
  lastDisplay_ = display;
  if (deviceRunning()) {
    moveVirtualDevice(display, leftDown && deviceLeftDown_);
    return;
  }
  core::Vec3 p, n;
  if (!pickSurface(display, p, n)) {
    if (!stroking_) scene_.setDrillVisible(false);
    renderView();
    return;
  }
  placeDrill(p, n, stroking_ && leftDown);
  renderView();
}

void MainWindow::onLeftPressed(QPointF display) {
  if (deviceRunning()) {
    deviceLeftDown_ = true;
    lastDisplay_ = display;
    moveVirtualDevice(display, true);
    return;
  }
  if (!workspace_) return;
  stats_->setDeviceMode(false);
  lastDisplay_ = display;
  workspace_->beginStroke();
  stroking_ = true;
  lastCenter_.reset();
  drillTimer_->start();
  drillTick();
}

void MainWindow::drillTick() {
  if (!stroking_) return;
  core::Vec3 p, n;
  if (pickSurface(lastDisplay_, p, n)) placeDrill(p, n, true);
  renderView();
}

void MainWindow::onLeftReleased(QPointF display) {
  if (deviceRunning()) {
    deviceLeftDown_ = false;
    moveVirtualDevice(display, false);
    return;
  }
  stroking_ = false;
  drillTimer_->stop();
  lastCenter_.reset();
  updateTitle();
  updateStats();
}

void MainWindow::undoStroke() {
  stopDevice();
  if (!workspace_) return;
  if (!workspace_->undo()) {
    statusBar()->showMessage(tr("Nothing to undo"), 3000);
    return;
  }
  refreshPickList();
  modified_ = true;
  updateTitle();
  updateStats();
  renderView();
}

void MainWindow::resetMesh() {
  stopDevice();
  if (!workspace_) return;
  workspace_->reset();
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
    workspace_->reset(p);
    refreshPickList();
    updateTitle();
    updateStats();
    renderView();
  });
}

void MainWindow::replayDrillPath(const QString& csvFile) {
  stopDevice();
  if (!workspace_) throw InputError("--drill: no mesh is open to drill");
  const std::vector<core::ToolPlacement> path = core::readToolPathCsv(csvFile.toStdString());
  const double r = burrRadius_->value();
  const std::vector<core::Capsule> capsules = core::sweepCapsules(path, r, 0.5 * r);
  workspace_->beginStroke();
  lastCenter_.reset();
  std::size_t i = 0;
  for (const core::Capsule& c : capsules) {
    lastStep_ = workspace_->drill(c);
    // Show progress now and then without letting rendering dominate a long path.
    if (++i % 16 == 0) {
      renderView();
      QApplication::processEvents();
    }
  }
  if (!capsules.empty()) {
    const core::Capsule& last = capsules.back();
    render::DrillPose pose;
    pose.center = last.b;
    pose.axis = handleAxis(normalized(sub(last.b, last.a)));
    pose.burrRadius = last.radius;
    pose.spinning = true;
    scene_.setDrill(pose);
  }
  modified_ = true;
  updateTitle();
  updateStats();
  renderView();
}

// ---- files --------------------------------------------------------------------------------------

void MainWindow::exportDialog(const QString& filter, const QString& suffix) {
  if (!hasScene()) {
    QMessageBox::information(this, tr("TetDrill"), tr("Open a mesh first."));
    return;
  }
  QSettings settings;
  const QString base = QFileInfo(source_).completeBaseName();
  const QString dir = settings.value("lastExportDir", QDir::homePath()).toString();
  QString file = QFileDialog::getSaveFileName(this, tr("Export"),
                                              dir + "/" + base + "-drilled" + suffix, filter);
  if (file.isEmpty()) return;
  if (!file.endsWith(suffix, Qt::CaseInsensitive)) file += suffix;
  settings.setValue("lastExportDir", QFileInfo(file).absolutePath());
  guarded(tr("Export %1").arg(QFileInfo(file).fileName()), [&] {
    exportTo(file);
    statusBar()->showMessage(tr("Wrote %1").arg(file), 5000);
  });
}

void MainWindow::exportTo(const QString& file) {
  const std::filesystem::path path = file.toStdString();
  const QString lower = file.toLower();
  if (lower.endsWith(".png")) {
    saveWindowScreenshot(file);
    return;
  }
  stopDevice();
  if (!workspace_) throw InputError(file.toStdString() + ": no drillable mesh is open to export");
  const core::HierarchicalMesh& mesh = workspace_->mesh();
  if (lower.endsWith(".vtu")) {
    io::writeSubTetsVtu(mesh.remainingSubTets(), path);
  } else if (lower.endsWith(".vtp") || lower.endsWith(".stl")) {
    io::writeSurface(mesh.visibleSurface(), path);
  } else if (lower.endsWith(render::kSessionExtension)) {
    render::SessionSettings s;
    s.burrRadiusMm = burrRadius_->value();
    s.spinning = spin_->isChecked();
    s.source = source_.toStdString();
    render::saveSession(path, mesh, s, scene_.erodedCapsules());
    modified_ = false;
    updateTitle();
  } else {
    throw InputError(file.toStdString() +
                     ": unknown export type (expected .vtu, .vtp, .stl, .png or .tdsession)");
  }
}

void MainWindow::saveWindowScreenshot(const QString& file) {
  // Make sure both Qt's widgets and VTK's frame are on the X screen before reading it back.
  QApplication::processEvents();
  renderView();
  QApplication::processEvents();
  QThread::msleep(50);
  renderView();
  QApplication::processEvents();
  QScreen* screen =
      windowHandle() != nullptr ? windowHandle()->screen() : QGuiApplication::primaryScreen();
  const QPixmap shot = screen->grabWindow(winId());
  if (shot.isNull()) throw ProcessingError("screenshot: could not read the window from X");
  const QString tmp = file + ".tmp-tetdrill";
  if (!shot.save(tmp, "PNG")) {
    QFile::remove(tmp);
    throw InputError(file.toStdString() + ": cannot write PNG");
  }
  QFile::remove(file);
  if (!QFile::rename(tmp, file)) {
    QFile::remove(tmp);
    throw InputError(file.toStdString() + ": cannot write PNG");
  }
}

void MainWindow::addRecent(const QString& file) {
  QSettings settings;
  QStringList recent = settings.value("recentFiles").toStringList();
  const QString abs = QFileInfo(file).absoluteFilePath();
  recent.removeAll(abs);
  recent.prepend(abs);
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue("recentFiles", recent);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  recentMenu_->clear();
  const QStringList recent = QSettings().value("recentFiles").toStringList();
  for (const QString& f : recent) {
    recentMenu_->addAction(
        QFileInfo(f).fileName() + "  (" + QFileInfo(f).path() + ")", this,
        [this, f] { guarded(tr("Open %1").arg(f), [&] { openInput(f, false); }); });
  }
  recentMenu_->setEnabled(!recent.isEmpty());
}

void MainWindow::autosave() {
  if (!workspace_ || !modified_ || deviceRunning()) return;
  const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
  QDir().mkpath(dir);
  const QString file = dir + "/autosave" + render::kSessionExtension;
  try {
    render::SessionSettings s;
    s.burrRadiusMm = burrRadius_->value();
    s.spinning = spin_->isChecked();
    s.source = source_.toStdString();
    render::saveSession(file.toStdString(), workspace_->mesh(), s, scene_.erodedCapsules());
    statusBar()->showMessage(tr("Autosaved to %1").arg(file), 3000);
  } catch (const std::exception& e) {
    statusBar()->showMessage(tr("Autosave failed: %1").arg(e.what()), 5000);
  }
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
  if (e->mimeData()->hasUrls()) e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
  const QList<QUrl> urls = e->mimeData()->urls();
  if (urls.isEmpty() || !urls.first().isLocalFile()) return;
  const QString file = urls.first().toLocalFile();
  e->acceptProposedAction();
  guarded(tr("Open %1").arg(QFileInfo(file).fileName()), [&] { openInput(file, false); });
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

QString MainWindow::statsJson() const {
  if (deviceRunning()) return "{\"mesh\": true, \"device_running\": true}";
  if (!workspace_)
    return QString("{\"mesh\": false, \"triangles\": %1}").arg(scene_.triangleCount());
  const core::HierarchicalMesh& m = workspace_->mesh();
  const core::HierarchyStats s = m.stats();
  // The last device session's stats (--device), one flat object.
  QString device;
  if (device_ != nullptr && device_->lastStats()) {
    const haptics::SimulationStats& d = *device_->lastStats();
    QJsonObject o;
    o["device"] = QString::fromStdString(d.device);
    o["haptic_ticks"] = static_cast<qint64>(d.ticks);
    o["haptic_target_hz"] = d.targetHz;
    o["haptic_achieved_hz"] = d.achievedHz;
    o["collision_steps"] = static_cast<qint64>(d.collisionSteps);
    o["collision_hz"] = d.collisionHz;
    o["max_force_n"] = d.maxForceN;
    o["max_live_force_n"] = device_->maxLiveForceN();
    o["force_limit_n"] = d.forceLimitN;
    o["erosion_events"] = static_cast<qint64>(d.erosionEvents);
    o["removed_volume_mm3"] = d.removedVolumeMm3;
    o["device_lost_events"] = static_cast<qint64>(d.deviceLostEvents);
    o["duration_s"] = d.durationS;
    o["all_forces_finite"] = d.allForcesFinite;
    device = ", \"device_session\": " +
             QString::fromUtf8(QJsonDocument(o).toJson(QJsonDocument::Compact));
  }
  return QString(
             "{\"mesh\": true, \"roots\": %1, \"nodes\": %2, \"visible_faces\": %3, "
             "\"triangles\": %4, \"initial_volume_mm3\": %5, \"removed_volume_mm3\": %6%7}")
      .arg(m.rootMesh().numTets())
      .arg(s.nodes)
      .arg(s.visibleFaces)
      .arg(scene_.triangleCount())
      .arg(m.initialVolumeMm3(), 0, 'f', 4)
      .arg(workspace_->removedVolumeMm3(), 0, 'f', 4)
      .arg(device);
}

// ---- drilling with a device (haptics Simulator, device_drill.h) ---------------------------------

void MainWindow::buildDeviceMenu() {
  device_ = new DeviceDrill(this);
  connect(device_, &DeviceDrill::telemetryUpdated, this, &MainWindow::onDeviceTelemetry);
  connect(device_, &DeviceDrill::finished, this, &MainWindow::onDeviceFinished);
  connect(device_, &DeviceDrill::deviceLost, this, [this](bool lost) {
    if (lost) {
      statusBar()->showMessage(
          tr("Device lost: the force fades to zero. Plug it back in to carry on."));
    } else {
      statusBar()->showMessage(tr("Device back"), 3000);
    }
  });
  QMenu* menu = menuBar()->addMenu(tr("&Device"));
  menu->setObjectName("deviceMenu");
  auto start = [this](const QString& spec) {
    guarded(tr("Start the device"), [&] { startDevice(spec); });
  };
  menu->addAction(tr("Drill with &virtual device (mouse)"), this, [start] { start("virtual"); });
  menu->addAction(tr("Drill with &HID device"), this, [start] { start("hid"); });
  hidMenu_ = menu->addMenu(tr("HID devices &detected"));
  connect(hidMenu_, &QMenu::aboutToShow, this, [this, start] {
    hidMenu_->clear();
    try {
      const std::vector<haptics::HidDeviceInfo> found = haptics::connectedHidDevices("");
      for (const haptics::HidDeviceInfo& d : found) {
        const QString id =
            QString("%1:%2").arg(d.vid, 4, 16, QChar('0')).arg(d.pid, 4, 16, QChar('0'));
        hidMenu_->addAction(QString::fromStdString(d.product) + " (" + id + ")", this,
                            [start, id] { start("hid:" + id); });
      }
      if (found.empty())
        hidMenu_->addAction(tr("(none with a profile is connected)"))->setEnabled(false);
    } catch (const std::exception& e) {
      hidMenu_->addAction(QString::fromLocal8Bit(e.what()))->setEnabled(false);
    }
  });
  menu->addAction(tr("Play scripted &trajectory…"), this, [this, start] {
    QSettings settings;
    const QString file = QFileDialog::getOpenFileName(
        this, tr("Device trajectory"), settings.value("lastDir", QDir::homePath()).toString(),
        tr("Device trajectory (t,x,y,z[,dx,dy,dz][,buttons]) (*.csv);;All files (*)"));
    if (!file.isEmpty()) start("scripted:" + file);
  });
  menu->addSeparator();
  stopDevice_ = menu->addAction(tr("&Stop device"), this, &MainWindow::stopDevice);
  stopDevice_->setEnabled(false);
}

bool MainWindow::deviceRunning() const { return device_ != nullptr && device_->running(); }

void MainWindow::startDevice(const QString& spec, double seconds) {
  if (!workspace_) throw InputError("--device: open a mesh first (cube12, a .vtu mesh or a CT)");
  stopDevice();
  stroking_ = false;
  drillTimer_->stop();
  DeviceSessionSettings settings;
  settings.spec = spec.toStdString();
  settings.burrRadiusMm = burrRadius_->value();
  settings.spinning = spin_->isChecked();
  settings.durationS = seconds;
  removedAtDeviceStart_ = workspace_->removedVolumeMm3();
  device_->start(*workspace_, settings);
  stats_->setDeviceMode(true);
  deviceLeftDown_ = false;
  rendersAtSample_ = renders_;
  msAtSample_ = clock_.elapsed();
  stopDevice_->setEnabled(true);
  stats_->setValue("device", spec + tr(" (running)"));
  statusBar()->showMessage(
      device_->virtualDevice() != nullptr
          ? tr("Virtual device: the mouse moves the burr; hold the left button to cut")
          : tr("Drilling with %1 (Device > Stop device ends it)").arg(spec),
      8000);
}

void MainWindow::stopDevice() {
  if (deviceRunning()) device_->stop();
}

void MainWindow::runDeviceSession(const QString& spec, double seconds) {
  const bool bounded = spec.startsWith("scripted:");
  startDevice(spec, seconds > 0.0 ? seconds : (bounded ? 0.0 : 5.0));
  if (deviceRunning()) {
    QEventLoop loop;
    connect(device_, &DeviceDrill::finished, &loop, &QEventLoop::quit);
    loop.exec();
  }
  device_->rethrowError();
}

void MainWindow::moveVirtualDevice(QPointF display, bool cutting) {
  haptics::VirtualDevice* v = device_->virtualDevice();
  core::Vec3 p, n;
  if (v == nullptr || !pickSurface(display, p, n)) return;
  // Resting on the surface, or pressed kDeviceBite of the radius into it: the penalty spring
  // then pushes back above the erosion threshold (haptics ErosionDriveParams).
  constexpr double kDeviceBite = 0.6;
  const double r = burrRadius_->value();
  const double lift = cutting ? (1.0 - kDeviceBite) * r : r;
  v->setPose({p[0] + lift * n[0], p[1] + lift * n[1], p[2] + lift * n[2]}, handleAxis(n),
             cutting && spin_->isChecked() ? haptics::kButtonSpin : 0u);
}

void MainWindow::onDeviceTelemetry(const haptics::LiveTelemetry& live) {
  if (live.ticks > 0) {
    render::DrillPose pose;
    pose.center = live.toolPosition;
    pose.axis = normalized(live.toolAxis);
    if (dot(pose.axis, pose.axis) < 0.5) pose.axis = {0.0, 0.0, 1.0};
    pose.burrRadius = burrRadius_->value();
    pose.spinning = live.spinning;
    if (pose.spinning) spinAngle_ = std::fmod(spinAngle_ + 47.0, 360.0);
    pose.spinAngleDeg = spinAngle_;
    scene_.setDrill(pose);
  }
  const double force = std::sqrt(dot(live.forceN, live.forceN));
  stats_->setValue("haptic",
                   QString("%1 Hz (%2 ticks)").arg(live.hapticHz, 0, 'f', 0).arg(live.ticks));
  stats_->setValue("collision", QString("%1 Hz").arg(live.collisionHz, 0, 'f', 0));
  stats_->setValue("force",
                   QString("%1 N%2").arg(force, 0, 'f', 2).arg(live.contact ? " (contact)" : ""));
  stats_->setValue("removed",
                   QString("%1 mm³").arg(removedAtDeviceStart_ + live.removedVolumeMm3, 0, 'f', 2));
  stats_->setValue("triangles", humanCount(static_cast<double>(scene_.triangleCount())));
  const qint64 now = clock_.elapsed();
  if (now - msAtSample_ >= 250) {
    LoopSample s;
    s.timeS = now / 1000.0;
    s.renderHz = static_cast<double>(renders_ - rendersAtSample_) * 1000.0 /
                 static_cast<double>(now - msAtSample_);
    s.collisionHz = live.collisionHz;
    s.hapticHz = live.hapticHz;
    s.forceN = force;
    stats_->addLoopSample(s);
    stats_->setValue("frame", QString("%1 ms").arg(lastFrameMs_, 0, 'f', 1));
    rendersAtSample_ = renders_;
    msAtSample_ = now;
  }
  renderView();
  // Held still, the mouse keeps cutting: pick again on the eroded surface (as drillTick does),
  // after the render, as the mouse path picks between frames.
  if (deviceLeftDown_) moveVirtualDevice(lastDisplay_, true);
}

void MainWindow::onDeviceFinished(const QString& error) {
  stopDevice_->setEnabled(false);
  deviceLeftDown_ = false;
  refreshPickList();
  if (const auto& s = device_->lastStats()) {
    if (s->removedVolumeMm3 > 0.0) modified_ = true;
    stats_->setValue("haptic",
                     QString("%1 Hz (%2 ticks)").arg(s->achievedHz, 0, 'f', 0).arg(s->ticks));
    stats_->setValue(
        "collision",
        QString("%1 Hz (%2 steps)").arg(s->collisionHz, 0, 'f', 0).arg(s->collisionSteps));
    stats_->setValue("device", tr("%1: %2 ticks at %3 Hz, max %4 N")
                                   .arg(QString::fromStdString(s->device))
                                   .arg(s->ticks)
                                   .arg(s->achievedHz, 0, 'f', 0)
                                   .arg(s->maxForceN, 0, 'f', 2));
  } else {
    stats_->setValue("device", tr("failed"));
  }
  statusBar()->showMessage(tr("Device session ended (Ctrl+Z undoes it)"), 5000);
  updateTitle();
  updateStats();
  renderView();
  if (!error.isEmpty() && !options_.automation) {
    showError(tr("Device session"), ProcessingError(error.toStdString()));
  }
}

// ---- benchmark ----------------------------------------------------------------------------------

QString MainWindow::runBenchmark(int steps) {
  if (!workspace_) throw InputError("--benchmark: no mesh is open");
  // A stroke across the visible surface as seen from the camera: pick along a horizontal line
  // through the middle of the view and drill there, rendering after every step as the GUI does.
  const int w = view_->width();
  const int h = view_->height();
  std::vector<double> frame, erode, update;
  workspace_->beginStroke();
  lastCenter_.reset();
  for (int i = 0; i < steps; ++i) {
    const double u = 0.3 + 0.4 * (i % 100) / 100.0;
    const QPointF display(u * w, 0.5 * h);
    core::Vec3 p, n;
    if (!pickSurface(display, p, n)) continue;
    placeDrill(p, n, true);
    erode.push_back(lastStep_.erodeMs);
    update.push_back(lastStep_.updateMs);
    frame.push_back(view_->renderNow());
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto p95 = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * v.size()))];
  };
  const core::HierarchyStats s = workspace_->mesh().stats();
  return QString(
             "{\"steps\": %1, \"burr_radius_mm\": %2, \"roots\": %3, \"nodes\": %4, "
             "\"triangles\": %5, \"frame_ms_median\": %6, \"frame_ms_p95\": %7, "
             "\"erode_ms_median\": %8, \"surface_update_ms_median\": %9, "
             "\"surface_update_ms_p95\": %10, \"view\": \"%11x%12\"}")
      .arg(frame.size())
      .arg(burrRadius_->value())
      .arg(workspace_->mesh().rootMesh().numTets())
      .arg(s.nodes)
      .arg(scene_.triangleCount())
      .arg(median(frame), 0, 'f', 2)
      .arg(p95(frame), 0, 'f', 2)
      .arg(median(erode), 0, 'f', 3)
      .arg(median(update), 0, 'f', 3)
      .arg(p95(update), 0, 'f', 3)
      .arg(w)
      .arg(h);
}

}  // namespace tetdrill::gui
