// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/sample_guard.h"

#include <algorithm>
#include <cmath>

namespace tetdrill::haptics {
namespace {

double distance(const Vec3& a, const Vec3& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

GuardedSample SampleGuard::check(double t, bool polled, DeviceSample& s) {
  GuardedSample g;
  const auto reject = [&](SampleFault f) {
    g.usable = false;
    g.fade = 0.0;
    g.fault = f;
    if (f != SampleFault::kNoData) ++rejected_;
    return g;
  };
  if (!polled) {
    haveLast_ = false;  // a device that comes back is followed from wherever it is
    return reject(SampleFault::kNoData);
  }
  bool finite = std::isfinite(s.t);
  for (int d = 0; d < 3; ++d)
    finite = finite && std::isfinite(s.position[d]) && std::isfinite(s.axis[d]);
  if (!finite) return reject(SampleFault::kNotFinite);
  for (int d = 0; d < 3; ++d) {
    if (std::abs(s.position[d]) > params_.maxCoordinateMm) return reject(SampleFault::kOutOfRange);
  }
  const double axisNorm =
      std::sqrt(s.axis[0] * s.axis[0] + s.axis[1] * s.axis[1] + s.axis[2] * s.axis[2]);
  if (!(axisNorm > 1e-9)) return reject(SampleFault::kOutOfRange);
  for (int d = 0; d < 3; ++d) s.axis[d] /= axisNorm;
  if (!haveLast_) {
    haveLast_ = true;
    lastPosition_ = s.position;
    lastSampleT_ = s.t;
    advancedAtT_ = t;
    g.usable = true;
    return g;
  }
  if (s.t < lastSampleT_) return reject(SampleFault::kTimeBackwards);
  if (s.t > lastSampleT_) {
    lastSampleT_ = s.t;
    advancedAtT_ = t;
  }
  if (distance(s.position, lastPosition_) > params_.maxJumpMm) {
    lastPosition_ = s.position;
    return reject(SampleFault::kJump);
  }
  lastPosition_ = s.position;
  const double age = t - advancedAtT_;
  if (age > params_.staleAfterS) {
    g.fade = params_.fadeS > 0.0
                 ? std::clamp(1.0 - (age - params_.staleAfterS) / params_.fadeS, 0.0, 1.0)
                 : 0.0;
    if (g.fade <= 0.0) return reject(SampleFault::kStalled);
  }
  g.usable = true;
  return g;
}

bool sweepAllowed(const SampleGuardParams& p, const Vec3& from, const Vec3& to, double dt) {
  const double allowed = std::max(p.maxSweepMm, p.maxSpeedMmPerS * std::max(0.0, dt));
  return distance(from, to) <= allowed;
}

}  // namespace tetdrill::haptics
