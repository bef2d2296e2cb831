// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to the simulator (simulator.h): the state each thread keeps for itself, shared by the
// loop (simulator.cpp), the drill model's part of it (simulator_drill.cpp) and the live
// telemetry (simulator_live.cpp).
#pragma once
#include <cstdint>

#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {

struct Simulator::HapticState {
  std::uint64_t ticks = 0, late = 0, skipped = 0, clamped = 0, stale = 0, lostTicks = 0;
  std::uint64_t toolSeq = 0;
  Vec3 lastGoodPosition{}, lastGoodAxis{0.0, 0.0, 1.0};  ///< shown while samples are refused
  double maxForce = 0.0;
  bool finite = true;
  bool realtime = false;
  std::int64_t prevWakeNs = -1;
  // Live rate: ticks and time at the start of the current window.
  double rateT0 = -1.0;
  std::uint64_t rateTicks0 = 0;
  double hz = 0.0;
  // The drill model (DrillParams).
  SpinState spin{};
  double spinT = -1.0;         ///< time of the previous tick (-1: none yet)
  double lastPressureN = 0.0;  ///< the previous tick's pressure: this tick's load and drag
  double lastFade = 1.0;       ///< the previous tick's stale-contact fade (the drag fades too)
  double rpmSum = 0.0, peakRpm = 0.0, stalledS = 0.0;
};

struct Simulator::CollisionState {
  std::uint64_t steps = 0;
  std::uint64_t contactSeq = 0;
  std::uint64_t erosionEvents = 0;
  std::uint64_t rejectedSweeps = 0;
  double removed = 0.0;
  double lastT = 0.0;
  bool placed = false;
  core::ErosionBudget budget;
  std::uint64_t loops = 0;  ///< steps with or without device data (the live rate)
  double rateT0 = -1.0;
  std::uint64_t rateSteps0 = 0;
  double hz = 0.0;
};

namespace simulator_detail {

/// Throws InputError on out-of-range drill settings (when the model is on).
void checkDrill(const DrillParams& drill);

}  // namespace simulator_detail

}  // namespace tetdrill::haptics
