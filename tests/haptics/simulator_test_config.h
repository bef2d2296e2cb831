// SPDX-License-Identifier: AGPL-3.0-or-later
// The simulator set-up the threaded haptics tests share: 1 kHz haptic loop, 200 Hz collision,
// a 1.5 mm burr on a 10 mm shaft, a 3 N device limit.
#pragma once
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {

inline SimulatorConfig testConfig() {
  SimulatorConfig c;
  c.hapticHz = 1000;
  c.collisionHz = 200;
  c.tool.burrRadiusMm = 1.5;
  c.tool.shaftLengthMm = 10.0;
  c.haptic.forceLimitN = 3.0;
  return c;
}

}  // namespace tetdrill::haptics
