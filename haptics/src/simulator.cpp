// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <thread>

#include "simulator_state.h"
#include "tetdrill/core/error.h"

namespace tetdrill::haptics {
namespace {

constexpr std::int64_t kNsPerS = 1000000000LL;

Quantiles quantiles(const DurationHistogram& h) {
  return Quantiles{h.quantileUs(0.5), h.quantileUs(0.99), h.quantileUs(0.999), h.maxUs()};
}

}  // namespace

Simulator::Simulator(core::HierarchicalMesh mesh, Device& device, SimulatorConfig config)
    : mesh_(std::move(mesh)),
      device_(device),
      config_(std::move(config)),
      tool_(config_.tool),
      detector_(config_.contact),
      surface_(core::BorderSurface::fromMesh(mesh_, config_.contact.cellSizeMm)),
      controller_(config_.haptic),
      guard_(config_.guard),
      changed_(mesh_.rootMesh().numTets(), config_.changedQueueCapacity),
      surfaces_(std::max<std::size_t>(1, config_.stepSurfaceQueueCapacity)),
      periodHist_(1000, 200 * 1000000LL),  // 1 us bins up to 200 ms
      tickHist_(100, 20 * 1000000LL),      // 0.1 us bins up to 20 ms
      latencyHist_(10000, 2 * kNsPerS),    // 10 us bins up to 2 s
      stepHist_(10000, 2 * kNsPerS) {
  if (!(config_.hapticHz >= 100.0 && config_.hapticHz <= 10000.0)) {
    throw InputError("hapticHz: " + std::to_string(config_.hapticHz) + " is outside 100..10000");
  }
  if (!(config_.collisionHz >= 1.0 && config_.collisionHz <= 5000.0)) {
    throw InputError("collision rate " + std::to_string(config_.collisionHz) +
                     " Hz is outside 1..5000");
  }
  if (!(config_.durationS >= 0.0)) {  // +infinity: until stop()
    throw InputError("durationS: must be a non-negative number of seconds");
  }
  if (!(config_.haptic.forceLimitN > 0.0)) throw InputError("force limit must be positive");
  simulator_detail::checkDrill(config_.drill);
  config_.budget.energyJ = 0.0;
}

Simulator::~Simulator() {
  StepSurface* ss = nullptr;
  while (surfaces_.pop(ss)) delete ss;
}

// Entries dropped earlier are owed: extract them again now (step_surface.cpp).
void Simulator::flushOwedSurfaces() {
  if (!publishesSurfaces() || (owedRoots_.empty() && owedCapsules_.empty())) return;
  publishStepSurface(collision_ ? collision_->lastT : 0.0, core::StepResult{}, nullptr);
}

double Simulator::effectiveDuration() const {
  if (config_.durationS > 0.0) return config_.durationS;
  if (device_.duration() > 0.0) return device_.duration();
  return 5.0;
}

void Simulator::hapticTick(double t, std::int64_t nowNs, HapticState& hs) {
  (void)nowNs;
  DeviceSample s;
  const bool polled = device_.poll(t, s);
  // A faulty sample (NaN, beyond 10 m, a jump, time backwards, stalled) counts as no data.
  const GuardedSample g = guard_.check(t, polled, s);
  const bool ok = g.usable;
  if (ok) {
    hs.lastGoodPosition = s.position;
    hs.lastGoodAxis = s.axis;
  } else {
    s.position = hs.lastGoodPosition;
    s.axis = hs.lastGoodAxis;
  }
  bool fresh = false;
  const ContactSnapshot& c = contactBuffer_.read(&fresh);
  if (fresh && c.sequence != 0) {
    latencyHist_.record(static_cast<std::int64_t>((t - c.computedAtS) * 1e9));
  }
  // The device's limit can change on hot-plug (another profile); never exceed either limit.
  const double limit = std::min(config_.haptic.forceLimitN, std::max(0.0, device_.forceLimitN()));
  controller_.setForceLimit(limit);
  Vec3 fixture{};
  if (ok && config_.structures) {
    fixture = fixtureForce(*config_.structures, s.position, config_.tool.burrRadiusMm,
                           config_.fixture, limit);
  }
  // The drill model (simulator_drill.cpp): spin, and the low-speed drag added to the fixture's.
  const DrillParams& dp = config_.drill;
  const double speed = dp.enabled ? drillTick(t, ok, s.buttons, c, fixture, hs) : 1.0;
  ForceOutput f = controller_.tick(t, s.position, ok, c, fixture, &s.axis);
  hs.lastPressureN = ok ? f.pressureN : 0.0;
  hs.lastFade = f.fade;
  for (double& component : f.force) component *= g.fade;  // a stalling device fades out
  const double mag =
      std::sqrt(f.force[0] * f.force[0] + f.force[1] * f.force[1] + f.force[2] * f.force[2]);
  if (!std::isfinite(mag)) hs.finite = false;
  if (ok) {
    device_.sendForce(t, f.force);
  } else {
    if (polled) device_.sendForce(t, Vec3{0.0, 0.0, 0.0});  // there, but its data is unusable
    ++hs.lostTicks;
  }
  hs.maxForce = std::max(hs.maxForce, mag);
  if (f.clamped) ++hs.clamped;
  if (f.fade < 1.0 && ok) ++hs.stale;
  ToolState ts;
  ts.sequence = ++hs.toolSeq;
  ts.t = t;
  ts.valid = ok;
  ts.position = s.position;
  ts.axis = s.axis;
  ts.spinning = dp.enabled ? ok && hs.spin.rpm > 1.0 : ok && (s.buttons & kButtonSpin) != 0;
  ts.speed = speed;
  ts.pressureN = ok ? f.pressureN : 0.0;
  ts.forceN = f.force;
  toolBuffer_.write(ts);
  if (logForces_) forceLog_.push_back(ForceSample{t, f.force, f.pressureN});
  ++hs.ticks;
  // The first tick too, so a reader sees data at once.
  if (hs.ticks % kLiveEveryTicks == 1) publishHapticLive(ts, c.active || c.passive, hs);
}

void Simulator::collisionStep(double t, CollisionState& cs) {
  const ToolState& ts = toolBuffer_.read();
  if (ts.sequence == 0 || !ts.valid) {
    cs.budget.energyJ = 0.0;
    cs.placed = false;  // when the device returns, place the tool afresh: no sweep across the gap
    publishCollisionLive(t, cs);
    return;  // no device data: the haptic side fades the old contact out
  }
  const double dt = cs.placed ? std::max(0.0, t - cs.lastT) : 0.0;
  cs.lastT = t;
  bool jumped = false;
  if (!cs.placed) {
    tool_.resetPose(ts.position, ts.axis);
    cs.placed = true;
  } else if (!sweepAllowed(config_.guard, tool_.burrCentre(), ts.position, dt)) {
    // A teleporting burr is re-placed, not swept: it must not carve a trench along the jump.
    tool_.resetPose(ts.position, ts.axis);
    ++cs.rejectedSweeps;
    cs.budget.energyJ = 0.0;
    jumped = true;
  } else {
    tool_.setPose(ts.position, ts.axis);
  }
  if (config_.onBurrStep) config_.onBurrStep(tool_.sweptBurr());
  // Erosion (§3.2) only while the burr spins and is pressed hard enough; the mesh charges each
  // erased node by its root's density.
  // With the drill model the energy rate is speed x force (spin.h); the burr's specific energy
  // (the budget) turns it into volume.
  const double e = jumped ? 0.0
                          : erosionEnergy(config_.erosion, ts.spinning, ts.pressureN, dt) *
                                (config_.drill.enabled ? ts.speed : 1.0);
  CollisionStepInfo info;
  if (config_.onCollisionStep) {
    info = {t, tool_.sweptBurr(), ts.axis, ts.spinning, e > 0.0, false, 0.0, ts.forceN, 0.0};
  }
  if (e > 0.0) {
    cs.budget.energyJ = std::min(cs.budget.energyJ + e, config_.erosion.maxStoredJ);
    info.energyJ = cs.budget.energyJ;
    const core::StepResult r = mesh_.erode(tool_.sweptBurr(), cs.budget);
    info.removedMm3 = r.removedVolumeMm3;
    if (!r.changedRoots.empty()) {
      info.changed = true;
      const core::Capsule burr = tool_.sweptBurr();
      info.cut = core::cutCapsule(burr, r);
      publishStepSurface(t, r, &burr);
      for (std::uint32_t root : r.changedRoots) changed_.publish(root);
      if (config_.onErosion) config_.onErosion(mesh_, r);
    }
    if (r.removedVolumeMm3 > 0.0) {
      ++cs.erosionEvents;
      cs.removed += r.removedVolumeMm3;
      erosionSites_.push_back(tool_.burrCentre());
    }
  } else {
    cs.budget.energyJ = 0.0;
  }
  if (config_.onCollisionStep) config_.onCollisionStep(info);
  const core::ContactResult& res = detector_.query(surface_, tool_);
  ContactSnapshot snap;
  snap.sequence = ++cs.contactSeq;
  snap.computedAtS = t;
  snap.toolTimeS = ts.t;
  snap.toolPosition = ts.position;
  snap.active = res.active.inContact;
  snap.depthMm = res.active.depth;
  for (int d = 0; d < 3; ++d) snap.normal[d] = -res.active.direction[d];
  snap.toolAxis = tool_.axis();
  for (const core::PassiveContact& pc : res.passive) {
    if (!snap.passive || pc.depth > snap.passiveDepthMm) {
      snap.passive = true;
      snap.passiveDepthMm = pc.depth;
      snap.passiveNormal = pc.normal;
      // The shaft point's lever arm along the axis, for the haptic tick's extrapolation.
      const Vec3& p = tool_.samples()[pc.sample].position;
      const Vec3& b = tool_.burrCentre();
      snap.passiveAlongMm = (p[0] - b[0]) * snap.toolAxis[0] + (p[1] - b[1]) * snap.toolAxis[1] +
                            (p[2] - b[2]) * snap.toolAxis[2];
    }
  }
  contactBuffer_.write(snap);
  ++cs.steps;
  publishCollisionLive(t, cs);
}

void Simulator::consumeChanged(std::uint64_t& received) {
  std::uint32_t root = 0;
  while (changed_.pop(root)) {
    ++received;
    if (config_.onChangedRoot) config_.onChangedRoot(root);
  }
  if (changed_.takeOverflow()) ++consumerOverflows_;
  if (config_.pullStepSurfaces || !config_.onStepSurface) return;  // popStepSurface() takes them
  StepSurface* ss = nullptr;
  while (surfaces_.pop(ss)) config_.onStepSurface(std::unique_ptr<StepSurface>(ss));
}

void Simulator::hapticThread(std::int64_t startNs, double duration) {
  HapticState& hs = *haptic_;
  if (config_.realtimePriority) hs.realtime = tryRealtimePriority(80);
  const auto periodNs = static_cast<std::int64_t>(std::llround(1e9 / config_.hapticHz));
  const auto minSpinNs = static_cast<std::int64_t>(config_.spinUs * 1000.0);
  const std::int64_t maxSpinNs = std::max(minSpinNs, periodNs * 2 / 5);
  std::int64_t spinNs = std::min(minSpinNs, maxSpinNs);
  double overshootEstimate = 0.0;  // decaying maximum of the sleep's wake-up delay, ns
  const auto lateNs =
      static_cast<std::int64_t>(config_.lateFraction * static_cast<double>(periodNs));
  const std::int64_t endNs = duration < 1e9 ? startNs + static_cast<std::int64_t>(duration * 1e9)
                                            : std::numeric_limits<std::int64_t>::max();
  std::int64_t deadline = startNs;
  if (config_.onHapticLoopEnter) config_.onHapticLoopEnter();
  for (;;) {
    const std::int64_t overshoot = sleepUntil(deadline, spinNs);
    const std::int64_t wake = monotonicNs();
    if (config_.adaptiveSpin) {
      // Half-life of about 700 ticks: one bad wake-up keeps the spin long for a second or so.
      overshootEstimate = std::max(overshootEstimate * 0.999, static_cast<double>(overshoot));
      spinNs = std::clamp(static_cast<std::int64_t>(overshootEstimate * 1.25) + 20000, minSpinNs,
                          maxSpinNs);
    }
    if (wake >= endNs || stopRequested_.load(std::memory_order_acquire)) break;
    if (wake - deadline > lateNs) ++hs.late;
    if (hs.prevWakeNs >= 0) periodHist_.record(wake - hs.prevWakeNs);
    hs.prevWakeNs = wake;
    hapticTick(static_cast<double>(wake - startNs) * 1e-9, wake, hs);
    const std::int64_t done = monotonicNs();
    tickHist_.record(done - wake);
    deadline += periodNs;
    if (done > deadline + periodNs) {  // fell more than a period behind: skip, don't burst
      const std::int64_t missed = (done - deadline) / periodNs;
      hs.skipped += static_cast<std::uint64_t>(missed);
      deadline += missed * periodNs;
    }
  }
  if (config_.onHapticLoopExit) config_.onHapticLoopExit();
  hapticDone_.store(true, std::memory_order_release);
}

void Simulator::collisionThread(std::int64_t startNs) {
  CollisionState& cs = *collision_;
  const auto periodNs = static_cast<std::int64_t>(std::llround(1e9 / config_.collisionHz));
  std::int64_t next = startNs;
  while (!hapticDone_.load(std::memory_order_acquire)) {
    const std::int64_t s = monotonicNs();
    collisionStep(static_cast<double>(s - startNs) * 1e-9, cs);
    const std::int64_t e = monotonicNs();
    stepHist_.record(e - s);
    next = std::max(next + periodNs, e);
    sleepUntil(next, 0);
  }
  flushOwedSurfaces();
  collisionDone_.store(true, std::memory_order_release);
}

void Simulator::consumerThread() {
  for (;;) {
    const bool done = collisionDone_.load(std::memory_order_acquire);
    consumeChanged(consumerReceived_);
    if (done) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(4));  // a renderer's frame pace
  }
}

// The fields both run modes report the same way: forces, device, erosion, consumer.
void Simulator::fillOutcome(SimulationStats& s, const HapticState& hs,
                            const CollisionState& cs) const {
  s.maxForceN = hs.maxForce;
  s.forceLimitN = std::min(config_.haptic.forceLimitN, std::max(0.0, device_.forceLimitN()));
  s.clampedTicks = hs.clamped;
  s.staleTicks = hs.stale;
  s.deviceLostTicks = hs.lostTicks;
  s.deviceLostEvents = device_.lostEvents();
  s.rejectedSamples = guard_.rejected();
  s.rejectedSweeps = cs.rejectedSweeps;
  s.erosionEvents = cs.erosionEvents;
  s.removedVolumeMm3 = cs.removed;
  s.remainingVolumeMm3 = mesh_.remainingVolumeMm3();
  s.changedRootsReceived = consumerReceived_;
  s.consumerOverflows = consumerOverflows_;
  s.surfacesPublished = surfacesPublished_;
  s.surfacesDropped = surfacesDropped_;
  s.surfaceRootsOwedAtEnd = owedRoots_.size();
  s.surfaceQueueCapacity = publishesSurfaces() ? surfaces_.capacity() : 0;
  s.allForcesFinite = hs.finite;
  s.device = device_.name();
  fillDrillOutcome(s, hs);
}

// Both run modes start afresh: thread states, guard, histograms, counters, owed surfaces.
void Simulator::resetRun(bool logForces) {
  haptic_ = std::make_unique<HapticState>();
  guard_ = SampleGuard(config_.guard);
  collision_ = std::make_unique<CollisionState>();
  collision_->budget = config_.budget;
  periodHist_.clear(), tickHist_.clear(), latencyHist_.clear(), stepHist_.clear();
  consumerReceived_ = consumerOverflows_ = 0;
  surfacesPublished_ = surfacesDropped_ = 0;
  owedRoots_.clear(), owedCapsules_.clear(), owedCells_.clear();
  logForces_ = logForces;
}

SimulationStats Simulator::run() {
  const double duration = effectiveDuration();
  resetRun(false);
  hapticDone_.store(false), collisionDone_.store(false);  // a stop() already asked for holds
  erosionSites_.reserve(4096);

  hapticLive_.write(HapticLive{});  // before the threads start: they take over as writers
  collisionLive_.write(CollisionLive{});
  device_.start();
  if (config_.drill.pedal) config_.drill.pedal->start();
  const std::int64_t startNs = monotonicNs() + 2000000;  // 2 ms for the threads to get going
  // A thread that throws (e.g. out of memory while refining) stops the run; the error is
  // rethrown here after every thread has finished, never left to std::terminate.
  std::exception_ptr collisionError, consumerError, hapticError;
  std::thread consumer([this, &consumerError] {
    try {
      consumerThread();
    } catch (...) {
      consumerError = std::current_exception();
      stop();
    }
  });
  std::thread collision([this, startNs, &collisionError] {
    try {
      collisionThread(startNs);
    } catch (...) {
      collisionError = std::current_exception();
      stop();
      // The haptic loop ends on stop(); wait for it so the consumer's exit condition holds.
      while (!hapticDone_.load(std::memory_order_acquire)) std::this_thread::yield();
      collisionDone_.store(true, std::memory_order_release);
    }
  });
  std::thread haptic([this, startNs, duration, &hapticError] {
    try {
      hapticThread(startNs, duration);
    } catch (...) {
      hapticError = std::current_exception();
      hapticDone_.store(true, std::memory_order_release);
    }
  });
  haptic.join();
  const std::int64_t endNs = monotonicNs();
  collision.join();
  consumer.join();
  device_.stop();
  if (config_.drill.pedal) config_.drill.pedal->stop();
  stopRequested_.store(false, std::memory_order_release);
  for (const std::exception_ptr& e : {hapticError, collisionError, consumerError}) {
    if (!e) continue;
    try {
      std::rethrow_exception(e);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& x) {
      throw ProcessingError(std::string("simulator: ") + x.what());
    }
  }

  SimulationStats s;
  const HapticState& hs = *haptic_;
  const CollisionState& cs = *collision_;
  const double elapsed = std::max(1e-9, static_cast<double>(endNs - startNs) * 1e-9);
  s.durationS = elapsed;
  s.targetHz = config_.hapticHz;
  s.ticks = hs.ticks;
  s.achievedHz = static_cast<double>(hs.ticks) / elapsed;
  s.lateTicks = hs.late;
  s.skippedTicks = hs.skipped;
  const double scheduled = static_cast<double>(hs.ticks + hs.skipped);
  s.onTimeFraction =
      scheduled > 0 ? static_cast<double>(hs.ticks - std::min(hs.ticks, hs.late)) / scheduled : 1.0;
  s.lateThresholdUs = config_.lateFraction * 1e6 / config_.hapticHz;
  s.periodUs = quantiles(periodHist_);
  s.tickUs = quantiles(tickHist_);
  s.realtimePriority = hs.realtime;
  s.collisionSteps = cs.steps;
  s.collisionHz = static_cast<double>(stepHist_.count()) / elapsed;
  s.collisionStepUs = quantiles(stepHist_);
  s.contactToForceUs = quantiles(latencyHist_);
  fillOutcome(s, hs, cs);
  return s;
}

SimulationStats Simulator::runDeterministic() {
  const double duration = effectiveDuration();
  resetRun(true);
  forceLog_.clear();
  if (!(duration < 1e6)) throw InputError("deterministic run: the duration must be finite");
  const double dtH = 1.0 / config_.hapticHz;
  const double dtC = 1.0 / config_.collisionHz;
  forceLog_.reserve(static_cast<std::size_t>(duration / dtH) + 2);
  spinLog_.clear();
  if (config_.drill.enabled) spinLog_.reserve(static_cast<std::size_t>(duration / dtH) + 2);
  if (config_.drill.pedal) config_.drill.pedal->start();
  hapticLive_.write(HapticLive{});
  collisionLive_.write(CollisionLive{});
  device_.start();
  double nextCollision = 0.0;
  const auto n = static_cast<std::uint64_t>(std::floor(duration / dtH + 1e-9));
  for (std::uint64_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dtH;
    hapticTick(t, 0, *haptic_);
    if (t + 1e-12 >= nextCollision) {
      collisionStep(t, *collision_);
      nextCollision += dtC;
      consumeChanged(consumerReceived_);
    }
  }
  flushOwedSurfaces();
  consumeChanged(consumerReceived_);
  device_.stop();
  if (config_.drill.pedal) config_.drill.pedal->stop();
  SimulationStats s;
  const HapticState& hs = *haptic_;
  const CollisionState& cs = *collision_;
  s.durationS = static_cast<double>(n) * dtH;
  s.targetHz = s.achievedHz = config_.hapticHz;
  s.ticks = hs.ticks;
  s.onTimeFraction = 1.0;
  s.collisionSteps = cs.steps;
  s.collisionHz = config_.collisionHz;
  s.contactToForceUs = quantiles(latencyHist_);
  fillOutcome(s, hs, cs);
  return s;
}

}  // namespace tetdrill::haptics
