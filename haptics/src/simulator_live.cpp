// SPDX-License-Identifier: AGPL-3.0-or-later
// The simulator's live telemetry (LiveTelemetry, simulator.h): the haptic and the collision
// thread each publish their part through a triple buffer; live() reads both.
#include "simulator_state.h"

namespace tetdrill::haptics {
namespace {

/// Window of the live rates (LiveTelemetry::hapticHz, collisionHz), s.
constexpr double kLiveRateWindowS = 0.25;

/// Events per second over windows of kLiveRateWindowS: updates `hz` when a window closes.
void updateRate(double t, std::uint64_t count, double& t0, std::uint64_t& count0, double& hz) {
  if (t0 < 0.0) {
    t0 = t;
    count0 = count;
    return;
  }
  if (t - t0 >= kLiveRateWindowS) {
    hz = static_cast<double>(count - count0) / (t - t0);
    t0 = t;
    count0 = count;
  }
}

}  // namespace

void Simulator::publishHapticLive(const ToolState& ts, bool contact, HapticState& hs) {
  updateRate(ts.t, hs.ticks, hs.rateT0, hs.rateTicks0, hs.hz);
  HapticLive live;
  live.t = ts.t;
  live.position = ts.position;
  live.axis = ts.axis;
  live.force = ts.forceN;
  live.spinning = ts.spinning;
  live.deviceOk = ts.valid;
  live.contact = contact;
  live.hz = hs.hz;
  live.ticks = hs.ticks;
  live.rpm = config_.drill.enabled ? hs.spin.rpm : 0.0;
  live.stalled = config_.drill.enabled && hs.spin.stalled;
  hapticLive_.write(live);
}

void Simulator::publishCollisionLive(double t, CollisionState& cs) {
  updateRate(t, ++cs.loops, cs.rateT0, cs.rateSteps0, cs.hz);
  CollisionLive live;
  live.hz = cs.hz;
  live.steps = cs.steps;
  live.erosionEvents = cs.erosionEvents;
  live.removed = cs.removed;
  live.surfacesDropped = surfacesDropped_;
  collisionLive_.write(live);
}

LiveTelemetry Simulator::live() const {
  const HapticLive& h = hapticLive_.read();
  const CollisionLive& c = collisionLive_.read();
  LiveTelemetry l;
  l.t = h.t;
  l.toolPosition = h.position;
  l.toolAxis = h.axis;
  l.spinning = h.spinning;
  l.deviceOk = h.deviceOk;
  l.forceN = h.force;
  l.contact = h.contact;
  l.hapticHz = h.hz;
  l.ticks = h.ticks;
  l.collisionHz = c.hz;
  l.collisionSteps = c.steps;
  l.erosionEvents = c.erosionEvents;
  l.removedVolumeMm3 = c.removed;
  l.surfacesDropped = c.surfacesDropped;
  l.rpm = h.rpm;
  l.stalled = h.stalled;
  return l;
}

}  // namespace tetdrill::haptics
