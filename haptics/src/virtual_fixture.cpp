// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/virtual_fixture.h"

#include <algorithm>
#include <cmath>

namespace tetdrill::haptics {

core::Vec3 fixtureForce(const core::StructureMonitor& structures, const core::Vec3& centre,
                        double radiusMm, const FixtureParams& params, double limitN) {
  core::Vec3 f{0, 0, 0};
  if (!params.enabled) return f;
  const core::Capsule burr{centre, centre, radiusMm};
  for (const auto& s : structures.structures()) {
    const core::BurrDistance d = core::burrDistance(*s.field, burr);
    if (!(d.distanceMm < s.marginMm)) continue;
    const double mag = params.stiffnessNPerMm * (s.marginMm - d.distanceMm);
    for (int a = 0; a < 3; ++a) f[a] += mag * d.awayDirection[a];
  }
  const double mag = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  const double limit = std::max(0.0, std::min(params.maxForceN, limitN));
  if (!std::isfinite(mag)) return {0, 0, 0};
  if (mag > limit && mag > 0) {
    for (double& c : f) c *= limit / mag;
  }
  return f;
}

}  // namespace tetdrill::haptics
