// SPDX-License-Identifier: AGPL-3.0-or-later
// MainWindow's Device menu: drilling with a device through the haptics Simulator
// (device_drill.h); the mouse drives the virtual device.
#include <QAction>
#include <QCheckBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QMenu>
#include <QMenuBar>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>

#include <cmath>

#include "tetdrill/core/error.h"
#include "tetdrill/gui/burr_rack.h"
#include "tetdrill/gui/device_drill.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/stats_panel.h"
#include "tetdrill/gui/structure_watch.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/haptics/device_factory.h"
#include "tetdrill/haptics/hid.h"
#include "window_support.h"

namespace tetdrill::gui {

using detail::dot;
using detail::humanCount;
using detail::normalized;

namespace {

/// The stats dock's "Dropped surfaces" row: step surfaces the GUI was too slow to take (the
/// collision thread's queue was full); they come late with a later step, never lost.
QString dropsText(std::uint64_t drops) {
  return drops == 0 ? QStringLiteral("none") : QString("%1 (shown late)").arg(drops);
}

}  // namespace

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
  buildPedalMenu(menu);
  menu->addSeparator();
  stopDevice_ = menu->addAction(tr("&Stop device"), this, &MainWindow::stopDevice);
  stopDevice_->setEnabled(false);
}

bool MainWindow::deviceRunning() const { return device_ != nullptr && device_->running(); }

void MainWindow::startDevice(const QString& spec, double seconds) {
  if (!workspace_) throw InputError("device: open a mesh first (cube12, a .vtu mesh or a CT)");
  stopDevice();
  stroking_ = false;
  drillTimer_->stop();
  DeviceSessionSettings settings;
  settings.spec = spec.toStdString();
  settings.burrRadiusMm = burrRadius_->value();
  settings.spinning = spin_->isChecked();
  settings.durationS = seconds;
  settings.structures = structures_->shared();  // the virtual fixture; warnings per step
  if (rack_->current() != nullptr) settings.burr = *rack_->current();
  settings.pedal = pedal_;
  removedAtDeviceStart_ = workspace_->removedVolumeMm3();
  endReplay();
  recordingAtDeviceStartS_ = recordingTimeS();
  device_->start(*workspace_, settings);
  // The session is one undoable stroke (lendMesh() took the snapshot).
  strokeStarts_.push_back(recording_.steps.size());
  stats_->setDeviceMode(true);
  deviceLeftDown_ = false;
  rendersAtSample_ = renders_;
  msAtSample_ = clock_.elapsed();
  stopDevice_->setEnabled(true);
  rack_->setEnabled(false);  // the burr is the session's; change it between sessions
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
  drainDeviceBurrSteps();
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
  stats_->setValue("drops", dropsText(live.surfacesDropped));
  stats_->setValue("update", QString("%1 ms").arg(scene_.lastUpdate().milliseconds, 0, 'f', 2));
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
  rack_->setEnabled(true);
  if (pedal_) pedal_->start();  // the simulator stopped it with the run; the mouse reads it too
  deviceLeftDown_ = false;
  drainDeviceBurrSteps();
  refreshPickList();
  if (const auto& s = device_->lastStats()) {
    recordDeviceSteps(device_->takeSteps(), recordingAtDeviceStartS_, s->forceLimitN,
                      device_->budget());
    if (s->removedVolumeMm3 > 0.0) modified_ = true;
    stats_->setValue("haptic",
                     QString("%1 Hz (%2 ticks)").arg(s->achievedHz, 0, 'f', 0).arg(s->ticks));
    stats_->setValue(
        "collision",
        QString("%1 Hz (%2 steps)").arg(s->collisionHz, 0, 'f', 0).arg(s->collisionSteps));
    stats_->setValue("drops", dropsText(s->surfacesDropped));
    // Ticks and rate are on the haptic row: the device row stays short.
    stats_->setValue(
        "device",
        tr("%1, max %2 N").arg(QString::fromStdString(s->device)).arg(s->maxForceN, 0, 'f', 2));
  } else {
    stats_->setValue("device", tr("failed"));
  }
  const std::uint64_t drops = device_->surfacesDropped();
  statusBar()->showMessage(
      drops == 0 ? tr("Device session ended (Ctrl+Z undoes it)")
                 : tr("Device session ended (Ctrl+Z undoes it); %1 surface updates dropped "
                      "(the view was behind; shown late)")
                       .arg(drops),
      drops == 0 ? 5000 : 10000);
  updateTitle();
  updateStats();
  renderView();
  if (!error.isEmpty() && !options_.automation) {
    showError(tr("Device session"), ProcessingError(error.toStdString()));
  }
}

}  // namespace tetdrill::gui
