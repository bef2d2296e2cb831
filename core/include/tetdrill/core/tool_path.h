// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool paths: timed burr placements read from CSV and turned into capsules that never skip
// material.
#pragma once
#include <string>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::core {

/// One placement of the burr centre at time t (s), position in mm, radius in mm (<= 0: default).
struct ToolPlacement {
  double t = 0.0;
  Vec3 center{};
  double radius = 0.0;
};

/// Reads a CSV with header `t,x,y,z` and an optional `radius` column (any column order; extra
/// columns ignored). Throws InputError "FILE:LINE: problem" on a missing column, a non-number,
/// NaN/inf, a negative radius, time going backwards, or an empty path.
std::vector<ToolPlacement> readToolPathCsv(const std::string& file);

/// Capsules swept between consecutive placements (a sphere for a single placement). Segments
/// longer than maxSegmentMm are split so that each capsule's length is at most that. Placements
/// with radius <= 0 take defaultRadius.
std::vector<Capsule> sweepCapsules(const std::vector<ToolPlacement>& path, double defaultRadius,
                                   double maxSegmentMm);

}  // namespace tetdrill::core
