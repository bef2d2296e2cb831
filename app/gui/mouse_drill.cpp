// SPDX-License-Identifier: AGPL-3.0-or-later
// MainWindow's mouse drilling: the burr follows the surface under the cursor (picked by
// render::SurfacePicker) and, while the left button is held, cuts there at kDrillTickMs.
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QStatusBar>
#include <QTimer>

#include <algorithm>

#include <cmath>

#include "tetdrill/core/vec3.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/stats_panel.h"
#include "tetdrill/gui/vtk_view.h"
#include "tetdrill/render/surface_picker.h"
#include "window_support.h"

namespace tetdrill::gui {

using core::cross;
using detail::dot;
using detail::normalized;

namespace {

/// While the left button is held the burr sinks this fraction of its radius into the surface
/// under the cursor per drill tick (kDrillTickMs, main_window.cpp).
constexpr double kBiteFraction = 0.35;
/// Shift+wheel: degrees of handpiece tilt per wheel notch, and the largest tilt either way.
constexpr double kTiltStepDeg = 5.0;
constexpr double kMaxTiltDeg = 60.0;

/// v rotated by `deg` degrees about unit axis k (Rodrigues).
core::Vec3 rotated(const core::Vec3& v, const core::Vec3& k, double deg) {
  const double a = deg * M_PI / 180.0;
  const double c = std::cos(a), s = std::sin(a), kv = dot(k, v);
  const core::Vec3 kxv = cross(k, v);
  return {v[0] * c + kxv[0] * s + k[0] * kv * (1 - c), v[1] * c + kxv[1] * s + k[1] * kv * (1 - c),
          v[2] * c + kxv[2] * s + k[2] * kv * (1 - c)};
}

}  // namespace

void MainWindow::refreshPickList() {
  if (!workspace_) {
    picker_->clear();
    return;
  }
  picker_->refresh();
}

bool MainWindow::pickSurface(QPointF display, core::Vec3& point, core::Vec3& normal) {
  if (!workspace_) return false;
  // Chunk splits add surface actors (undo, reset and d_max refresh the list themselves).
  if (picker_->stale()) refreshPickList();
  return picker_->pick(display.x(), display.y(), point, normal);
}

bool MainWindow::pickInView(QPointF widgetPos, core::Vec3& point, core::Vec3& normal) {
  return pickSurface(view_->toDisplay(widgetPos), point, normal);
}

core::Vec3 MainWindow::handleAxis(const core::Vec3& normal) const {
  // Like a handpiece held from above and slightly in front: up the screen, out of the surface
  // and a little towards the viewer, so that shaft and handle are seen from the side.
  const render::CameraFrame cam = scene_.cameraFrame();
  const core::Vec3& up = cam.viewUp;
  const core::Vec3& dir = cam.directionOfProjection;
  core::Vec3 axis = normalized({0.5 * normal[0] + 0.8 * up[0] - 0.3 * dir[0],
                                0.5 * normal[1] + 0.8 * up[1] - 0.3 * dir[1],
                                0.5 * normal[2] + 0.8 * up[2] - 0.3 * dir[2]});
  // Shift+wheel tilts the handle towards (+) or away from the viewer about the screen's
  // horizontal axis; Ctrl+Shift+wheel tilts it to the right (+) or left about the view direction.
  const core::Vec3 right = normalized(cross(dir, up));
  if (tiltForwardDeg_ != 0.0) axis = rotated(axis, right, tiltForwardDeg_);
  if (tiltSideDeg_ != 0.0) axis = rotated(axis, normalized(dir), tiltSideDeg_);
  return normalized(axis);
}

void MainWindow::tiltMouseDrill(double steps, bool sideways) {
  double& deg = sideways ? tiltSideDeg_ : tiltForwardDeg_;
  deg = std::clamp(deg + steps * kTiltStepDeg, -kMaxTiltDeg, kMaxTiltDeg);
  statusBar()->showMessage(
      QString("Handpiece tilt: %1° towards the viewer, %2° to the right (Shift+wheel, "
              "Ctrl+Shift+wheel)")
          .arg(tiltForwardDeg_, 0, 'f', 0)
          .arg(tiltSideDeg_, 0, 'f', 0),
      3000);
  if (deviceRunning()) return;  // the virtual device takes the new axis with the next move
  core::Vec3 p, n;
  if (pickSurface(lastDisplay_, p, n)) placeDrill(p, n, false);
  renderView();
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
  if (drilling && spin_->isChecked()) {
    drillTo(pose.center, pose.axis);
  } else {
    showStructuresAt(pose.center);
  }
}

void MainWindow::drillTo(const core::Vec3& center, const core::Vec3& axis) {
  core::Capsule c;
  c.a = lastCenter_.value_or(center);
  c.b = center;
  c.radius = burrRadius_->value();
  lastCenter_ = center;
  // A rack burr cuts with a budget (drill_kit.cpp), no burr kinematically.
  core::ErosionBudget budget;
  const bool budgeted = mouseBurrBudget(budget);
  const double energyJ = budget.energyJ;
  lastStep_ = budgeted ? workspace_->drill(c, &budget) : workspace_->drill(c);
  if (budgeted) mouseEnergyLeftJ_ = budget.energyJ;
  observeStructures(c);
  recordStep(c, axis, true, lastStep_.removedVolumeMm3, recordingTimeS(),
             budgeted ? energyJ : -1.0);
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
  endReplay();  // drilling on from the replayed moment
  beginRecordedStroke();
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

}  // namespace tetdrill::gui
