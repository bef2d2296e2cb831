// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/tool.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "tetdrill/core/error.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {
namespace {

Vec3 normalised(const Vec3& v, bool& ok) {
  const double n = norm(v);
  ok = n > 1e-12 && std::isfinite(n);
  if (!ok) return v;
  return {v[0] / n, v[1] / n, v[2] / n};
}

}  // namespace

Tool::Tool(ToolParams params) : params_(params) {
  if (!(params_.burrRadiusMm >= 0.5 && params_.burrRadiusMm <= 5.0)) {
    throw InputError("tool: burr radius " + std::to_string(params_.burrRadiusMm) +
                     " mm is outside 0.5..5 mm");
  }
  if (params_.shaftRadiusMm <= 0.0) params_.shaftRadiusMm = 0.4 * params_.burrRadiusMm;
  if (!(params_.shaftLengthMm > 0.0) || !(params_.sampleSpacingMm > 0.0) ||
      params_.pointsPerRing < 1) {
    throw InputError("tool: shaft length, sample spacing and points per ring must be positive");
  }
  SamplePoint burr;
  burr.radius = params_.burrRadiusMm;
  burr.active = true;
  samples_.push_back(burr);
  // Passive rings start where the shaft leaves the burr sphere, evenly spaced along the shaft.
  const double start = std::sqrt(std::max(0.0, params_.burrRadiusMm * params_.burrRadiusMm -
                                                   params_.shaftRadiusMm * params_.shaftRadiusMm));
  const int rings =
      static_cast<int>(std::floor((params_.shaftLengthMm - start) / params_.sampleSpacingMm + 0.5));
  for (int ring = 0; ring < rings; ++ring) {
    const double s = start + (ring + 0.5) * params_.sampleSpacingMm;
    for (int k = 0; k < params_.pointsPerRing; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / params_.pointsPerRing;
      localOffsets_.push_back(
          {s, params_.shaftRadiusMm * std::cos(phi), params_.shaftRadiusMm * std::sin(phi)});
      samples_.push_back(SamplePoint{});
    }
  }
  resetPose({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0});
}

void Tool::setPose(const Vec3& burrCentre, const Vec3& axis) { place(burrCentre, axis, true); }

void Tool::resetPose(const Vec3& burrCentre, const Vec3& axis) { place(burrCentre, axis, false); }

void Tool::place(const Vec3& centre, const Vec3& axis, bool keepPrevious) {
  bool ok = false;
  const Vec3 a = normalised(axis, ok);
  if (ok) axis_ = a;
  // An orthonormal frame (axis, u, v) around the shaft.
  const Vec3 helper = std::abs(axis_[0]) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  bool okU = false;
  const Vec3 u = normalised(cross(axis_, helper), okU);
  const Vec3 v = cross(axis_, u);
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    SamplePoint& sp = samples_[i];
    Vec3 p = centre;
    if (i > 0) {
      const Vec3& o = localOffsets_[i - 1];
      for (int d = 0; d < 3; ++d) p[d] += o[0] * axis_[d] + o[1] * u[d] + o[2] * v[d];
    }
    sp.previousPosition = keepPrevious ? sp.position : p;
    sp.position = p;
  }
}

Capsule Tool::sweptBurr() const {
  return Capsule{samples_[0].previousPosition, samples_[0].position, params_.burrRadiusMm};
}

}  // namespace tetdrill::core
