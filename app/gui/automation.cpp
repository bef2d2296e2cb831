// SPDX-License-Identifier: AGPL-3.0-or-later
// MainWindow's unattended steps (main.cpp's --drill, --device, --benchmark and --report).
#include <QApplication>
#include <QDoubleSpinBox>
#include <QEventLoop>
#include <QJsonDocument>
#include <QJsonObject>

#include <algorithm>

#include "tetdrill/core/error.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/gui/device_drill.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/vtk_view.h"
#include "window_support.h"

namespace tetdrill::gui {

using detail::normalized;
using detail::sub;

void MainWindow::replayDrillPath(const QString& csvFile) {
  stopDevice();
  if (!workspace_) throw InputError("--drill: no mesh is open to drill");
  const std::vector<core::ToolPlacement> path = core::readToolPathCsv(csvFile.toStdString());
  const double r = burrRadius_->value();
  const std::vector<core::Capsule> capsules = core::sweepCapsules(path, r, 0.5 * r);
  const std::vector<double> times = core::sweepCapsuleTimes(path, 0.5 * r);
  // The shaft where the file gives it (dx,dy,dz or qw,qx,qy,qz columns), else along the motion.
  const std::vector<core::Vec3> axes = core::sweepCapsuleAxes(path, 0.5 * r);
  endReplay();
  beginRecordedStroke();
  lastCenter_.reset();
  // Recorded at the path's own times, from now on the recording's clock.
  const double t0 = recordingTimeS() - (path.empty() ? 0.0 : path.front().t);
  std::size_t i = 0;
  for (const core::Capsule& c : capsules) {
    lastStep_ = workspace_->drill(c);
    observeStructures(c);
    core::Vec3 axis = normalized(sub(c.b, c.a));
    if (detail::dot(axis, axis) < 0.5) axis = {0.0, 0.0, 1.0};
    if (i < axes.size()) axis = axes[i];
    recordStep(c, axis, true, lastStep_.removedVolumeMm3, t0 + times[i]);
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
    pose.axis = axes.empty() ? handleAxis(normalized(sub(last.b, last.a))) : axes.back();
    pose.burrRadius = last.radius;
    pose.spinning = true;
    scene_.setDrill(pose);
  }
  modified_ = true;
  updateTitle();
  updateStats();
  renderView();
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

QString MainWindow::runBenchmark(int steps) {
  if (!workspace_) throw InputError("--benchmark: no mesh is open");
  // A stroke across the visible surface as seen from the camera: pick along a horizontal line
  // through the middle of the view and drill there, rendering after every step as the GUI does.
  const int w = view_->width();
  const int h = view_->height();
  std::vector<double> frame, erode, update;
  endReplay();
  beginRecordedStroke();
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
  // The project's one percentile rule; `*_median` keys are aliases of `*_p50` for one release
  // (doc/03-formats.md).
  const double frameP50 = core::percentile(frame, 0.5);
  const double erodeP50 = core::percentile(erode, 0.5);
  const double updateP50 = core::percentile(update, 0.5);
  const core::HierarchyStats s = workspace_->mesh().stats();
  return QString(
             "{\"steps\": %1, \"burr_radius_mm\": %2, \"roots\": %3, \"nodes\": %4, "
             "\"triangles\": %5, \"frame_ms_p50\": %6, \"frame_ms_median\": %6, "
             "\"frame_ms_p95\": %7, \"erode_ms_p50\": %8, \"erode_ms_median\": %8, "
             "\"surface_update_ms_p50\": %9, \"surface_update_ms_median\": %9, "
             "\"surface_update_ms_p95\": %10, \"view\": \"%11x%12\"}")
      .arg(frame.size())
      .arg(burrRadius_->value())
      .arg(workspace_->mesh().rootMesh().numTets())
      .arg(s.nodes)
      .arg(scene_.triangleCount())
      .arg(frameP50, 0, 'f', 2)
      .arg(core::percentile(frame, 0.95), 0, 'f', 2)
      .arg(erodeP50, 0, 'f', 3)
      .arg(updateP50, 0, 'f', 3)
      .arg(core::percentile(update, 0.95), 0, 'f', 3)
      .arg(w)
      .arg(h);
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
    o["surfaces_published"] = static_cast<qint64>(d.surfacesPublished);
    o["surfaces_dropped"] = static_cast<qint64>(d.surfacesDropped);
    o["eroded_capsules"] = static_cast<qint64>(device_->sessionCapsules().size());
    o["live_triangles"] = static_cast<qint64>(device_->liveTriangles());
    o["duration_s"] = d.durationS;
    o["all_forces_finite"] = d.allForcesFinite;
    device = ", \"device_session\": " +
             QString::fromUtf8(QJsonDocument(o).toJson(QJsonDocument::Compact));
  }
  // Structures at risk (--structures): closest approaches, warning events, level sequence.
  const QString structures = structuresJson();
  if (!structures.isEmpty()) device += ", \"structures\": " + structures;
  return QString(
             "{\"mesh\": true, \"roots\": %1, \"nodes\": %2, \"visible_faces\": %3, "
             "\"triangles\": %4, \"initial_volume_mm3\": %5, \"removed_volume_mm3\": %6, "
             "\"erosion_threads\": %7%8}")
      .arg(m.rootMesh().numTets())
      .arg(s.nodes)
      .arg(s.visibleFaces)
      .arg(scene_.triangleCount())
      .arg(m.initialVolumeMm3(), 0, 'f', 4)
      .arg(workspace_->removedVolumeMm3(), 0, 'f', 4)
      .arg(m.params().threads)
      .arg(device);
}

}  // namespace tetdrill::gui
