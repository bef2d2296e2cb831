// SPDX-License-Identifier: AGPL-3.0-or-later
// A repulsive "virtual fixture" around structures at risk: inside a structure's margin the
// device is pushed away from it, stiffer the deeper the burr goes, clamped. Called from the
// haptic loop: no allocation, no locks (the distance fields are immutable).
#pragma once
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::haptics {

/// Fixture parameters; defaults suit the desktop devices of data/devices.
struct FixtureParams {
  bool enabled = true;
  double stiffnessNPerMm = 1.0;  ///< force per mm of margin entered
  double maxForceN = 2.0;        ///< clamp of the fixture force alone (the device limit clamps all)
};

/// The fixture force (N) on a spherical burr (centre, radius mm): for every structure whose burr
/// distance d is below its margin m, stiffness * (m - d) along the direction away from it; the
/// sum clamped to min(maxForceN, limitN). Zero when disabled or far from every structure.
core::Vec3 fixtureForce(const core::StructureMonitor& structures, const core::Vec3& centre,
                        double radiusMm, const FixtureParams& params, double limitN);

}  // namespace tetdrill::haptics
