// SPDX-License-Identifier: AGPL-3.0-or-later
// The drill model inside the simulator (DrillParams, spin.h): the burr's settings, the haptic
// tick's spin and low-speed drag, and the drill's part of the stats.
#include <algorithm>

#include "simulator_state.h"
#include "tetdrill/core/error.h"

namespace tetdrill::haptics {

void simulator_detail::checkDrill(const DrillParams& drill) {
  if (!drill.enabled) return;
  const SpinParams& sp = drill.spin;
  if (!(sp.maxRpm > 0.0 && sp.maxRpm < 1e7) || !(sp.spinUpTauS >= 0.0) ||
      !(sp.spinDownTauS >= 0.0) || !(sp.stallTorqueNmm > 0.0) || !(drill.friction >= 0.0)) {
    throw InputError(
        "drill: max rpm, stall torque must be positive, time constants and "
        "friction non-negative");
  }
}

void applyBurr(SimulatorConfig& config, const Burr& burr) {
  config.tool.burrRadiusMm = burr.radiusMm();
  config.haptic.stiffnessNPerMm = burr.stiffnessNPerMm;
  config.budget.specificEnergyJPerMm3 = burr.specificEnergyJPerMm3;
  config.drill.friction = burr.friction;
  config.drill.burr = burr.id();
  config.drill.enabled = true;
}

// The spin follows the command under the load of the previous tick's pressure; below full speed
// the burr drags along the surface (added before the clamp, like the fixture).
double Simulator::drillTick(double t, bool ok, std::uint32_t buttons, const ContactSnapshot& c,
                            Vec3& fixture, HapticState& hs) {
  const DrillParams& dp = config_.drill;
  const double dt = hs.spinT >= 0.0 && t > hs.spinT ? t - hs.spinT : 1.0 / config_.hapticHz;
  hs.spinT = t;
  double command = 0.0;
  if (ok) command = dp.pedal ? dp.pedal->level(t) : ((buttons & kButtonSpin) != 0 ? 1.0 : 0.0);
  const double load = loadTorqueNmm(dp.friction, hs.lastPressureN, config_.tool.burrRadiusMm);
  hs.spin = stepSpin(dp.spin, hs.spin, command, load, dt);
  const double speed = speedFraction(dp.spin, hs.spin.rpm);
  hs.rpmSum += hs.spin.rpm;
  hs.peakRpm = std::max(hs.peakRpm, hs.spin.rpm);
  if (hs.spin.stalled) hs.stalledS += dt;
  if (ok && c.sequence != 0 && c.active) {
    const Vec3 drag = dragForce(dp.spin, dp.friction, hs.lastPressureN, c.normal,
                                controller_.velocity(), hs.spin.rpm);
    for (int d = 0; d < 3; ++d) fixture[d] += drag[d] * hs.lastFade;
  }
  if (logForces_) spinLog_.push_back(SpinSample{t, command, hs.spin.rpm, hs.spin.stalled});
  return speed;
}

void Simulator::fillDrillOutcome(SimulationStats& s, const HapticState& hs) const {
  s.drillModel = config_.drill.enabled;
  if (!s.drillModel) return;
  s.burr = config_.drill.burr;
  s.specificEnergyJPerMm3 = config_.budget.specificEnergyJPerMm3;
  s.pedal = config_.drill.pedal ? config_.drill.pedal->name() : "";
  s.meanRpm = hs.ticks > 0 ? hs.rpmSum / static_cast<double>(hs.ticks) : 0.0;
  s.peakRpm = hs.peakRpm;
  s.timeStalledS = hs.stalledS;
}

}  // namespace tetdrill::haptics
