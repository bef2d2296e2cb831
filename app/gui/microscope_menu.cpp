// SPDX-License-Identifier: AGPL-3.0-or-later
// View ▸ Microscope (zoom steps 4×–16× at a fixed working distance, + / - to step) and
// View ▸ Stereo (anaglyph, side by side, crystal eyes where the display has a stereo visual),
// with their status bar label. The optics are in tetdrill_render (camera_presets.h, stereo.h).
#include <QtGui/qguiapplication_platform.h>
#include <QAction>
#include <QActionGroup>
#include <QCursor>
#include <QGuiApplication>
#include <QLabel>
#include <QMenu>
#include <QStatusBar>

#include <array>
#include <cmath>

#include "tetdrill/core/error.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/stereo.h"

namespace tetdrill::gui {

void MainWindow::buildMicroscopeMenu(QMenu* viewMenu) {
  QMenu* scope = viewMenu->addMenu(tr("&Microscope"));
  scope->setObjectName("microscopeMenu");
  scope->setToolTipsVisible(true);
  auto* zooms = new QActionGroup(this);
  for (const double z : render::kMicroscopeZooms) {
    QAction* a = scope->addAction(
        tr("%1× (field %2 mm)").arg(z).arg(render::microscopeFieldMm(z), 0, 'g', 3));
    a->setObjectName(QString("microscope%1x").arg(z));
    a->setCheckable(true);
    a->setToolTip(tr("Operating microscope at %1 mm working distance, focused on the drill or "
                     "the surface point under the mouse")
                      .arg(render::kMicroscopeWorkingDistanceMm));
    zooms->addAction(a);
    connect(a, &QAction::triggered, this,
            [this, z] { guarded(tr("Microscope"), [&] { setMicroscope(z); }); });
    microscopeZooms_.push_back(a);
  }
  scope->addSeparator();
  QAction* in = scope->addAction(tr("Zoom &in"), this, [this] {
    guarded(tr("Microscope"),
            [&] { setMicroscope(render::nextMicroscopeZoom(microscopeZoom_, +1)); });
  });
  in->setObjectName("microscopeZoomIn");
  in->setShortcuts({QKeySequence(Qt::Key_Plus), QKeySequence(Qt::Key_Equal)});
  QAction* out = scope->addAction(tr("Zoom &out"), this, [this] {
    guarded(tr("Microscope"),
            [&] { setMicroscope(render::nextMicroscopeZoom(microscopeZoom_, -1)); });
  });
  out->setObjectName("microscopeZoomOut");
  out->setShortcut(QKeySequence(Qt::Key_Minus));

  QMenu* stereo = viewMenu->addMenu(tr("S&tereo"));
  stereo->setObjectName("stereoMenu");
  stereo->setToolTipsVisible(true);
  auto* modes = new QActionGroup(this);
  struct Entry {
    render::StereoMode mode;
    const char* label;
    const char* tip;
  };
  const std::array<Entry, 4> entries{{
      {render::StereoMode::kOff, QT_TR_NOOP("&Off"), QT_TR_NOOP("One picture")},
      {render::StereoMode::kAnaglyph, QT_TR_NOOP("&Anaglyph (red-cyan glasses)"),
       QT_TR_NOOP("Left eye in red, right eye in cyan")},
      {render::StereoMode::kSideBySide, QT_TR_NOOP("&Side by side"),
       QT_TR_NOOP("Left eye in the left half, right eye in the right half (a stereo viewer, "
                  "or parallel free viewing)")},
      {render::StereoMode::kCrystalEyes, QT_TR_NOOP("&Crystal eyes (quad-buffered)"),
       QT_TR_NOOP("Shutter glasses on a stereo display")},
  }};
  std::string noStereoWhy;
  auto* x11 = qGuiApp->nativeInterface<QNativeInterface::QX11Application>();
  const bool quadBuffered =
      x11 != nullptr && render::displayOffersStereoVisual(x11->display(), &noStereoWhy);
  if (x11 == nullptr) noStereoWhy = "Crystal eyes needs an X11 (xcb) display.";
  for (const Entry& e : entries) {
    QAction* a = stereo->addAction(tr(e.label));
    a->setObjectName(QString("stereo-%1").arg(render::stereoModeName(e.mode)));
    a->setCheckable(true);
    a->setChecked(e.mode == render::StereoMode::kOff);
    a->setToolTip(tr(e.tip));
    if (e.mode == render::StereoMode::kCrystalEyes && !quadBuffered) {
      a->setEnabled(false);
      a->setToolTip(QString::fromStdString(noStereoWhy));
    }
    modes->addAction(a);
    const render::StereoMode mode = e.mode;
    connect(a, &QAction::triggered, this, [this, mode] {
      guarded(tr("Stereo"), [&] { setStereo(render::stereoModeName(mode)); });
    });
    stereoModes_.push_back(a);
  }
  statusScope_ = new QLabel();
  statusScope_->setObjectName("statusMicroscope");
  statusScope_->setContentsMargins(0, 0, 12, 0);  // apart from the mesh counters beside it
  statusScope_->hide();
  statusBar()->addPermanentWidget(statusScope_);
}

core::Vec3 MainWindow::microscopeFocus() {
  // The surface point under the mouse, else the drill, else where the microscope looks now,
  // else the last cut, else the middle of the bone.
  const QPoint local = view_->mapFromGlobal(QCursor::pos());
  core::Vec3 p{};
  core::Vec3 n{};
  if (view_->isVisible() && view_->rect().contains(local) &&
      pickSurface(view_->toDisplay(local), p, n))
    return p;
  if (scene_.drillVisible() && lastCenter_) return *lastCenter_;
  const render::CameraFrame cam = scene_.cameraFrame();
  if (microscopeOn_) {
    const double d = render::kMicroscopeWorkingDistanceMm;
    return {cam.position[0] + d * cam.directionOfProjection[0],
            cam.position[1] + d * cam.directionOfProjection[1],
            cam.position[2] + d * cam.directionOfProjection[2]};
  }
  if (!scene_.erodedCapsules().empty()) return scene_.erodedCapsules().back().b;
  const std::array<double, 6> b = scene_.bounds();
  return {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
}

void MainWindow::setMicroscope(double zoom) {
  render::MicroscopeView v;
  v.zoom = render::parseMicroscopeZoom(QString::number(zoom).toStdString(), "microscope zoom");
  v.focus = microscopeFocus();
  // The surgeon's viewing direction is kept: the microscope looks the way the view looked.
  const render::CameraFrame cam = scene_.cameraFrame();
  v.directionOfProjection = cam.directionOfProjection;
  v.viewUp = cam.viewUp;
  render::applyMicroscope(scene_.renderer(), v);
  microscopeOn_ = true;
  microscopeZoom_ = v.zoom;
  view_->setWheelStepsZoom(true);
  updateMicroscopeStatus();
  renderView();
}

void MainWindow::wheelMicroscope(double steps) {
  if (!microscopeOn_) return;
  zoomWheelNotches_ += steps;
  const int whole = static_cast<int>(std::trunc(zoomWheelNotches_));
  if (whole == 0) return;
  zoomWheelNotches_ -= whole;
  // Like the zoom knob of a surgical microscope: only the field changes. The focus (the point
  // the microscope looks at, kMicroscopeWorkingDistanceMm ahead) and the viewing direction stay.
  const render::CameraFrame cam = scene_.cameraFrame();
  const double d = render::kMicroscopeWorkingDistanceMm;
  render::MicroscopeView v;
  v.zoom = render::nextMicroscopeZoom(microscopeZoom_, whole);
  v.focus = {cam.position[0] + d * cam.directionOfProjection[0],
             cam.position[1] + d * cam.directionOfProjection[1],
             cam.position[2] + d * cam.directionOfProjection[2]};
  v.directionOfProjection = cam.directionOfProjection;
  v.viewUp = cam.viewUp;
  render::applyMicroscope(scene_.renderer(), v);
  microscopeZoom_ = v.zoom;
  updateMicroscopeStatus();
  renderView();
}

void MainWindow::leaveMicroscope() {
  microscopeOn_ = false;
  zoomWheelNotches_ = 0.0;
  view_->setWheelStepsZoom(false);
  updateMicroscopeStatus();
}

void MainWindow::setStereo(const QString& name) {
  const render::StereoMode mode = render::parseStereoMode(name.toStdString(), "stereo");
  if (mode == render::StereoMode::kCrystalEyes) {
    for (QAction* a : stereoModes_)
      if (a->objectName() == "stereo-crystal-eyes" && !a->isEnabled())
        throw InputError("stereo: crystal-eyes: " + a->toolTip().toStdString());
  }
  render::applyStereo(view_->renderWindow(), mode);
  stereo_ = mode;
  for (QAction* a : stereoModes_)
    a->setChecked(a->objectName() == QString("stereo-%1").arg(render::stereoModeName(mode)));
  updateMicroscopeStatus();
  renderView();
}

void MainWindow::updateMicroscopeStatus() {
  for (QAction* a : microscopeZooms_)
    a->setChecked(microscopeOn_ &&
                  a->objectName() == QString("microscope%1x").arg(microscopeZoom_));
  QStringList parts;
  if (microscopeOn_)
    parts << tr("Microscope %1× · field %2 mm · %3 mm working distance")
                 .arg(microscopeZoom_)
                 .arg(render::microscopeFieldMm(microscopeZoom_), 0, 'g', 3)
                 .arg(render::kMicroscopeWorkingDistanceMm);
  if (stereo_ != render::StereoMode::kOff)
    parts << tr("stereo: %1").arg(render::stereoModeName(stereo_));
  statusScope_->setText(parts.join(tr(" · ")));
  statusScope_->setVisible(!parts.isEmpty());
}

}  // namespace tetdrill::gui
