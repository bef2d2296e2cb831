// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/device_drill.h"

#include <QTimer>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>

#include "tetdrill/core/error.h"
#include "tetdrill/core/vec3.h"
#include "tetdrill/haptics/device_factory.h"
#include "tetdrill/haptics/hid.h"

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
  cfg.onRootSurface = [this](std::unique_ptr<haptics::RootSurface> rs) {
    const std::lock_guard<std::mutex> lock(pendingMutex_);  // consumer thread, not haptic
    pending_.push_back(std::move(rs));
  };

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
  burrRadius_ = settings.burrRadiusMm;
  live_ = haptics::LiveTelemetry{};
  maxLiveForce_ = 0.0;
  lost_ = false;
  lastCutCentre_.reset();
  lastRemoved_ = 0.0;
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
  std::vector<std::unique_ptr<haptics::RootSurface>> batch;
  {
    const std::lock_guard<std::mutex> lock(pendingMutex_);
    batch.swap(pending_);
  }
  if (batch.empty() || workspace_ == nullptr) return;
  // The scene asks for the changed roots only: serve them from this batch (the newest copy of a
  // root listed twice wins).
  std::unordered_map<std::uint32_t, const core::SurfaceMesh*> latest;
  std::vector<std::uint32_t> roots;
  roots.reserve(batch.size());
  for (const auto& rs : batch) {
    if (latest.insert_or_assign(rs->root, &rs->surface).second) roots.push_back(rs->root);
  }
  // Shade the new cut with the burr's sphere (BoneScene's crater normals): the burr swept from
  // where it last cut to where it is now.
  if (live_.removedVolumeMm3 > lastRemoved_) {
    core::Capsule c;
    c.b = live_.toolPosition;
    c.a = lastCutCentre_.value_or(c.b);
    c.radius = burrRadius_;
    workspace_->scene().addErodedCapsule(c);
    lastCutCentre_ = c.b;
    lastRemoved_ = live_.removedVolumeMm3;
  }
  workspace_->scene().updateRootsFrom(
      [&latest](std::uint32_t root, core::SurfaceMesh& out) {
        const core::SurfaceMesh& s = *latest.at(root);
        const auto base = static_cast<std::uint32_t>(out.points.size() / 3);
        out.points.insert(out.points.end(), s.points.begin(), s.points.end());
        for (const auto& t : s.triangles)
          out.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
        out.rootId.insert(out.rootId.end(), s.triangles.size(), root);
      },
      roots);
}

void DeviceDrill::tick() {
  if (!sim_) return;
  live_ = sim_->live();
  maxLiveForce_ = std::max(maxLiveForce_, core::norm(live_.forceN));
  if (live_.removedVolumeMm3 <= lastRemoved_ && !live_.spinning) lastCutCentre_.reset();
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
  drainSurfaces();  // whatever the consumer delivered last (it has finished)
  {
    const std::lock_guard<std::mutex> lock(pendingMutex_);
    pending_.clear();
  }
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
