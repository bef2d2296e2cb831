// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/device_drill.h"

#include <QTimer>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>

#include "tetdrill/core/error.h"
#include "tetdrill/core/vec3.h"
#include "tetdrill/haptics/device_factory.h"
#include "tetdrill/haptics/hid.h"
#include "tetdrill/render/step_surface_scene.h"

namespace tetdrill::gui {

namespace {

/// GUI refresh while a session runs (the paper's rendering thread: 30 Hz and up).
constexpr int kTickMs = 33;

/// Forwards to a device but clears the spin button, so the burr never cuts (spin off in the
/// tool dock). Lock-free like the device it wraps.
class SpinMaskedDevice final : public haptics::Device {
 public:
  explicit SpinMaskedDevice(std::unique_ptr<haptics::Device> inner) : inner_(std::move(inner)) {}
  [[nodiscard]] std::string name() const override { return inner_->name(); }
  [[nodiscard]] double forceLimitN() const override { return inner_->forceLimitN(); }
  bool poll(double t, haptics::DeviceSample& out) override {
    const bool ok = inner_->poll(t, out);
    out.buttons &= ~haptics::kButtonSpin;
    return ok;
  }
  void sendForce(double t, const core::Vec3& f) override { inner_->sendForce(t, f); }
  [[nodiscard]] bool finished(double t) const override { return inner_->finished(t); }
  [[nodiscard]] double duration() const override { return inner_->duration(); }
  void start() override { inner_->start(); }
  void stop() override { inner_->stop(); }
  [[nodiscard]] std::uint64_t lostEvents() const override { return inner_->lostEvents(); }

 private:
  std::unique_ptr<haptics::Device> inner_;
};

}  // namespace

DeviceDrill::DeviceDrill(QObject* parent) : QObject(parent) {
  timer_ = new QTimer(this);
  timer_->setInterval(kTickMs);
  connect(timer_, &QTimer::timeout, this, &DeviceDrill::tick);
}

DeviceDrill::~DeviceDrill() { stop(); }

void DeviceDrill::start(render::DrillWorkspace& workspace, const DeviceSessionSettings& settings) {
  if (running()) throw InputError("a device session is already running (Device > Stop device)");
  if (workspace.lent()) throw ProcessingError("the mesh is lent to another session");
  if (!(settings.burrRadiusMm >= 0.5 && settings.burrRadiusMm <= 5.0)) {
    throw InputError("burr radius: device drilling needs 0.5..5 mm, got " +
                     std::to_string(settings.burrRadiusMm) + " mm");
  }
  const core::HierarchicalMesh& mesh = workspace.mesh();
  std::unique_ptr<haptics::Device> device =
      haptics::makeDevice(settings.spec, settings.profiles, mesh.rootMesh(), settings.burrRadiusMm,
                          settings.forceLimitN);
  if (settings.spec == "hid" || settings.spec.rfind("hid:", 0) == 0) {
    std::optional<std::pair<std::uint16_t, std::uint16_t>> vidPid;
    if (settings.spec.size() > 4) vidPid = haptics::parseVidPid(settings.spec.substr(4));
    if (haptics::connectedHidDevices(settings.profiles, vidPid).empty()) {
      throw InputError("device spec: no HID device matching '" + settings.spec +
                       "' and a profile is connected (plugged in? permissions?)");
    }
  }
  virtual_ = dynamic_cast<haptics::VirtualDevice*>(device.get());
  if (!settings.spinning && virtual_ == nullptr) {
    device = std::make_unique<SpinMaskedDevice>(std::move(device));
  }

  haptics::SimulatorConfig cfg;
  cfg.tool.burrRadiusMm = settings.burrRadiusMm;
  cfg.haptic.forceLimitN = settings.forceLimitN;
  if (settings.burr) haptics::applyBurr(cfg, *settings.burr);  // the rack's burr
  if (settings.pedal) {
    cfg.drill.pedal = settings.pedal;
    cfg.drill.enabled = true;
  }
  cfg.durationS = settings.durationS > 0.0   ? settings.durationS
                  : device->duration() > 0.0 ? 0.0  // the script's length
                                             : std::numeric_limits<double>::infinity();
  budget_ = cfg.budget;
  steps_.clear();
  // Every collision step, for the session recording: written by the collision thread only, read
  // by the GUI after the run thread is joined (takeSteps()).
  cfg.onCollisionStep = [this](const haptics::CollisionStepInfo& step) { steps_.push_back(step); };
  // One surface path: the collision thread extracts each step's changed render cells once (for
  // its own contact surface and for the scene) and queues them with the step's exact capsule;
  // the GUI timer takes them (lock-free). With smooth cuts it also re-extracts the cells whose
  // corners the new capsule moves, as BoneScene::updateRoots() does for the mouse.
  cfg.pullStepSurfaces = true;
  cfg.moreRenderCells = workspace.scene().rootsNearCopy();
  // Test hook: a tiny queue forces drops (tests/app/test_gui_device.cpp).
  if (const char* q = std::getenv("TETDRILL_TEST_SURFACE_QUEUE"); q != nullptr && *q != '\0') {
    cfg.stepSurfaceQueueCapacity = static_cast<std::size_t>(std::max(1L, std::atol(q)));
  }

  if (settings.structures) {
    cfg.structures = settings.structures;
    burrSteps_ = std::make_unique<haptics::SpscQueue<core::Capsule>>(1u << 13);
    cfg.onBurrStep = [q = burrSteps_.get()](const core::Capsule& c) { q->push(c); };
  } else {
    burrSteps_.reset();
  }

  core::HierarchicalMesh lent = workspace.lendMesh();
  try {
    sim_ = std::make_unique<haptics::Simulator>(std::move(lent), *device, std::move(cfg));
  } catch (...) {
    workspace.cancelLend();  // the mesh went into the failed constructor: restore the snapshot
    virtual_ = nullptr;
    throw;
  }
  workspace_ = &workspace;
  device_ = std::move(device);
  capsulesAtStart_ = workspace.scene().erodedCapsuleCount();
  surfacesDropped_ = 0;
  sessionCapsules_.clear();
  live_ = haptics::LiveTelemetry{};
  maxLiveForce_ = 0.0;
  lost_ = false;
  error_ = nullptr;
  lastError_ = nullptr;
  lastStats_.reset();
  done_.store(false);
  thread_ = std::thread([this] {
    try {
      stats_ = sim_->run();
    } catch (...) {
      error_ = std::current_exception();
    }
    done_.store(true, std::memory_order_release);
  });
  timer_->start();
}

void DeviceDrill::drainSurfaces() {
  if (!sim_ || workspace_ == nullptr) return;
  // The batch (about 8 steps per frame) as one entry: each cell is shaded once, with the newest
  // triangles; the exact capsules first (they shade the cut), then the cells.
  render::showQueuedStepSurfaces(workspace_->scene(), *sim_);
}

void DeviceDrill::tick() {
  if (!sim_) return;
  live_ = sim_->live();
  maxLiveForce_ = std::max(maxLiveForce_, core::norm(live_.forceN));
  surfacesDropped_ = live_.surfacesDropped;
  drainSurfaces();
  const bool lostNow = live_.ticks > 0 && !live_.deviceOk;
  if (lostNow != lost_) {
    lost_ = lostNow;
    emit deviceLost(lost_);
  }
  emit telemetryUpdated(live_);
  if (done_.load(std::memory_order_acquire)) finish();
}

void DeviceDrill::stop() {
  if (!sim_) return;
  sim_->stop();
  finish();
}

void DeviceDrill::finish() {
  if (!sim_) return;
  timer_->stop();
  if (thread_.joinable()) thread_.join();
  live_ = sim_->live();
  // The drill is shown where the device left it (the last timer tick may be well before the end:
  // a scripted session that only turns the handpiece ended showing its early tilt).
  emit telemetryUpdated(live_);
  // Whatever the collision thread queued last (it has finished), then what dropped entries owe.
  if (workspace_ != nullptr) render::showStepSurfacesAfterRun(workspace_->scene(), *sim_);
  liveTriangles_ = workspace_->scene().triangleCount();
  // The exact capsules of the session, from the collision steps (complete even when entries
  // were dropped): the scene's list is made exactly that before the mesh is shown again, so a
  // saved session holds the capsules the collision thread cut, bit for bit (a budget-limited
  // step's with its cut radius, core::cutCapsule; the .tdrec keeps the burr and the energy).
  sessionCapsules_.clear();
  for (const haptics::CollisionStepInfo& step : steps_) {
    if (step.changed) sessionCapsules_.push_back(step.cut);
  }
  render::BoneScene& scene = workspace_->scene();
  scene.truncateErodedCapsules(capsulesAtStart_);
  for (const core::Capsule& c : sessionCapsules_) scene.addErodedCapsule(c);
  if (!error_) surfacesDropped_ = stats_.surfacesDropped;
  workspace_->returnMesh(sim_->takeMesh());
  sim_.reset();
  device_.reset();
  virtual_ = nullptr;
  workspace_ = nullptr;
  QString message;
  if (error_) {
    lastError_ = error_;
    error_ = nullptr;
    try {
      std::rethrow_exception(lastError_);
    } catch (const std::exception& e) {
      message = QString::fromLocal8Bit(e.what());
    }
  } else {
    lastStats_ = stats_;
  }
  emit finished(message);
}

void DeviceDrill::rethrowError() {
  if (lastError_) {
    std::exception_ptr e = lastError_;
    lastError_ = nullptr;
    std::rethrow_exception(e);
  }
}

}  // namespace tetdrill::gui
