// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/force_model.h"

#include <algorithm>
#include <cmath>

#include "tetdrill/core/vec3.h"

namespace tetdrill::haptics {
using core::dot;

ForceOutput HapticController::tick(double t, const Vec3& position, bool deviceValid,
                                   const ContactSnapshot& contact, const Vec3& extraForceN,
                                   const Vec3* axis) {
  ForceOutput out;
  if (!deviceValid) {
    haveLast_ = false;
    velocity_ = {};
    out.fade = 0.0;
    return out;
  }
  // Device velocity (mm/s) from position differences, smoothed: damping on raw differences of a
  // quantised position would be noise.
  if (haveLast_ && t > lastT_) {
    const double dt = t - lastT_;
    const double a = std::clamp(params_.velocityFilter, 0.0, 1.0);
    for (int d = 0; d < 3; ++d) {
      const double v = (position[d] - lastPosition_[d]) / dt;
      velocity_[d] = (1.0 - a) * velocity_[d] + a * v;
    }
  }
  haveLast_ = true;
  lastT_ = t;
  lastPosition_ = position;

  Vec3 f{};
  if (contact.sequence == 0 && dot(extraForceN, extraForceN) == 0.0) return out;
  // Stale contact data (the collision thread stalled): fade out rather than keep pushing.
  const double age = t - contact.computedAtS;
  if (age > params_.staleAfterS) {
    out.fade = params_.fadeS > 0.0
                   ? std::clamp(1.0 - (age - params_.staleAfterS) / params_.fadeS, 0.0, 1.0)
                   : 0.0;
  }

  // Extrapolation (§3.3): the contact plane stays where the collision thread found it; the depth
  // follows the device along its normal until the next collision update.
  const Vec3 moved{position[0] - contact.toolPosition[0], position[1] - contact.toolPosition[1],
                   position[2] - contact.toolPosition[2]};
  if (contact.sequence != 0 && contact.active) {
    const double depth = contact.depthMm - dot(moved, contact.normal);
    if (depth > 0.0) {
      out.depthMm = depth;
      const double spring = params_.stiffnessNPerMm * depth;
      // Damping resists motion into the surface only (no sticky pull when leaving).
      const double vn = dot(velocity_, contact.normal);
      const double damp = vn < 0.0 ? -params_.dampingNsPerMm * vn : 0.0;
      const double mag = spring + damp;
      out.pressureN = spring;
      for (int d = 0; d < 3; ++d) f[d] += mag * contact.normal[d];
    }
  }
  if (contact.sequence != 0 && contact.passive) {
    // The shaft point moves with the burr and, when the handpiece turns, by its lever arm.
    Vec3 pointMoved = moved;
    if (axis != nullptr) {
      for (int d = 0; d < 3; ++d)
        pointMoved[d] += contact.passiveAlongMm * ((*axis)[d] - contact.toolAxis[d]);
    }
    const double depth = contact.passiveDepthMm - dot(pointMoved, contact.passiveNormal);
    if (depth > 0.0) {
      const double spring = params_.stiffnessNPerMm * depth;
      for (int d = 0; d < 3; ++d) f[d] += spring * contact.passiveNormal[d];
    }
  }
  const double mag = std::sqrt(dot(f, f));
  if (!std::isfinite(mag)) {  // never command garbage
    return ForceOutput{};
  }
  out.unclampedN = mag;
  const double limit = std::max(0.0, params_.forceLimitN);
  double scale = out.fade;
  if (mag > limit) {
    out.clamped = true;
    scale *= limit / mag;
  }
  for (int d = 0; d < 3; ++d) out.force[d] = f[d] * scale;
  // The extra force (virtual fixture) is computed fresh every tick: it does not fade with stale
  // contact data; the sum is clamped to the same limit.
  if (dot(extraForceN, extraForceN) > 0.0) {
    for (int d = 0; d < 3; ++d) out.force[d] += extraForceN[d];
    const double total = std::sqrt(dot(out.force, out.force));
    if (!std::isfinite(total)) return ForceOutput{};
    out.unclampedN = std::max(out.unclampedN, total);
    if (total > limit) {
      out.clamped = true;
      for (double& c : out.force) c *= limit / total;
    }
  }
  return out;
}

double erosionEnergy(const ErosionDriveParams& p, bool spinning, double pressureN, double dt) {
  if (!spinning || !(pressureN >= p.pressureThresholdN) || !(dt > 0.0)) return 0.0;
  return p.joulesPerNewtonSecond * pressureN * dt;
}

}  // namespace tetdrill::haptics
