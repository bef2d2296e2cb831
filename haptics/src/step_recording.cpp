// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/step_recording.h"

namespace tetdrill::haptics {

core::RecordedStep recordedStep(const CollisionStepInfo& c) {
  core::RecordedStep s;
  s.tS = c.t;
  s.burr = c.burr;
  s.axis = c.axis;
  s.spinning = c.spinning;
  s.erosion = c.eroded ? core::StepErosion::Budget : core::StepErosion::None;
  s.energyJ = c.energyJ;
  s.forceN = c.forceN;
  s.removedMm3 = c.removedMm3;
  return s;
}

}  // namespace tetdrill::haptics
