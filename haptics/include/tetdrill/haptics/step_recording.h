// SPDX-License-Identifier: AGPL-3.0-or-later
// A simulator's collision step as a session-recording step (core/recording.h): what
// `tetdrill simulate --record-session` and the GUI's device sessions write, so that a replay
// erodes with the same burr and budget energy.
#pragma once
#include "tetdrill/core/recording.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {

/// The step at the simulation's own time (t_s = step.t); cumulativeMm3 is left 0 (the recording
/// writer sums).
core::RecordedStep recordedStep(const CollisionStepInfo& step);

}  // namespace tetdrill::haptics
