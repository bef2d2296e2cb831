// SPDX-License-Identifier: AGPL-3.0-or-later
// Drilling with a device in tetdrill-gui: the haptics Simulator's three threads (paper §3) run on
// a mesh lent by the DrillWorkspace; the GUI thread only reads the simulator's live telemetry and
// the step surfaces its collision thread extracts once per step (haptics::StepSurface: the changed
// render cells' triangles and the exact capsules, taken from one lock-free queue), and gets the
// mesh back when the session ends.
#pragma once
#include <QObject>
#include <QString>

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/lockfree.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/render/drill_workspace.h"

class QTimer;

namespace tetdrill::gui {

/// What a device session is started with.
struct DeviceSessionSettings {
  /// As the CLI's --device: "virtual", "scripted:PATH.csv", "hid" or "hid:VID:PID".
  std::string spec = "virtual";
  std::string profiles;  ///< HID profile folder ("" searches as the CLI does)
  double burrRadiusMm = 1.5;
  /// Off: the burr never cuts (the device's spin button is masked; the virtual device never
  /// sets it).
  bool spinning = true;
  double forceLimitN = 3.0;
  /// 0: a script's length, until stop() for the other devices.
  double durationS = 0.0;
  /// Structures at risk (may be null): the haptic loop adds the virtual fixture inside their
  /// margins, and every collision step's swept burr is queued for popBurrStep().
  std::shared_ptr<const core::StructureMonitor> structures;
  /// A burr of the catalogue (the GUI's burr rack): haptics::applyBurr (its radius replaces
  /// burrRadiusMm; the drill's speed and load model on).
  std::optional<haptics::Burr> burr;
  /// The spin command (a foot pedal; null: the spin button): the drill model on.
  std::shared_ptr<haptics::PedalSource> pedal;
};

/// One device session at a time: owns the Device and the Simulator (run() on a std::thread).
/// A GUI timer (about 30 Hz) moves the changed roots' triangles into the BoneScene, emits the
/// live telemetry and, when the run ends (script over, stop(), an error), joins the thread and
/// returns the mesh to the workspace.
class DeviceDrill : public QObject {
  Q_OBJECT

 public:
  explicit DeviceDrill(QObject* parent = nullptr);
  ~DeviceDrill() override;

  /// Starts a session on the workspace's mesh. `workspace` must outlive the session (stop()
  /// before destroying or replacing it). Throws InputError for a bad spec, a missing file or
  /// profile, or a HID spec without a matching connected device; the workspace is unchanged then.
  void start(render::DrillWorkspace& workspace, const DeviceSessionSettings& settings);
  /// Ends the session now (joins the threads, returns the mesh); nothing when none runs.
  void stop();
  [[nodiscard]] bool running() const { return sim_ != nullptr; }
  /// The virtual device of a "virtual" session (the mouse sets its pose), else nullptr.
  [[nodiscard]] haptics::VirtualDevice* virtualDevice() const { return virtual_; }
  /// The last telemetry read (zero before the first tick).
  [[nodiscard]] const haptics::LiveTelemetry& telemetry() const { return live_; }
  /// Stats of the last finished session.
  [[nodiscard]] const std::optional<haptics::SimulationStats>& lastStats() const {
    return lastStats_;
  }
  /// Largest force magnitude seen through the telemetry of the current/last session, N.
  [[nodiscard]] double maxLiveForceN() const { return maxLiveForce_; }
  /// The collision steps of the last finished session (moved out: a second call gives none),
  /// for the session recording.
  [[nodiscard]] std::vector<haptics::CollisionStepInfo> takeSteps() { return std::move(steps_); }
  /// The material-resistance parameters the last session eroded with.
  [[nodiscard]] const core::ErosionBudget& budget() const { return budget_; }
  /// Rethrows the error that ended the last session, if one did (once: it is forgotten then);
  /// nothing otherwise.
  void rethrowError();
  /// Step surfaces dropped so far because the queue to the GUI was full (the current or last
  /// session; their cells and capsules came with a later one).
  [[nodiscard]] std::uint64_t surfacesDropped() const { return surfacesDropped_; }
  /// The exact capsules that changed the mesh in the last finished session, in order (the
  /// collision thread's swept burrs; the scene shades the cut with them and sessions save them).
  [[nodiscard]] const std::vector<core::Capsule>& sessionCapsules() const {
    return sessionCapsules_;
  }
  /// Triangles the scene showed at the end of the last session, built from the step surfaces
  /// alone (before the mesh came back and was shown afresh): a check that nothing was lost.
  [[nodiscard]] std::size_t liveTriangles() const { return liveTriangles_; }
  /// The next swept burr of a collision step (sessions with structures; GUI thread). The
  /// collision thread queues them without locks or allocation; a full queue drops steps.
  bool popBurrStep(core::Capsule& out) { return burrSteps_ && burrSteps_->pop(out); }

 signals:
  /// Every timer tick while running: the surface has been updated, the drill can be placed.
  void telemetryUpdated(const tetdrill::haptics::LiveTelemetry& live);
  /// The device stopped giving data (true) or came back (false).
  void deviceLost(bool lost);
  /// The session ended and the workspace has its mesh back; `error` is empty on success.
  void finished(const QString& error);

 private:
  void tick();
  void finish();
  void drainSurfaces();

  QTimer* timer_ = nullptr;
  render::DrillWorkspace* workspace_ = nullptr;
  std::unique_ptr<haptics::Device> device_;
  haptics::VirtualDevice* virtual_ = nullptr;
  std::unique_ptr<haptics::Simulator> sim_;
  std::thread thread_;
  std::atomic<bool> done_{false};
  haptics::SimulationStats stats_;  // written by the run thread, read after join
  std::exception_ptr error_;        // likewise
  std::exception_ptr lastError_;
  std::optional<haptics::SimulationStats> lastStats_;
  haptics::LiveTelemetry live_;
  double maxLiveForce_ = 0.0;
  bool lost_ = false;
  std::size_t capsulesAtStart_ = 0;  ///< the scene's capsules before the session
  std::uint64_t surfacesDropped_ = 0;
  std::size_t liveTriangles_ = 0;
  std::vector<core::Capsule> sessionCapsules_;
  core::ErosionBudget budget_{};
  std::vector<haptics::CollisionStepInfo> steps_;  // see takeSteps()

  // Swept burrs for the structure warnings: collision thread -> GUI timer.
  std::unique_ptr<haptics::SpscQueue<core::Capsule>> burrSteps_;
};

}  // namespace tetdrill::gui
