// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool paths: timed burr placements read from CSV and turned into capsules that never skip
// material.
#pragma once
#include <string>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::core {

/// One placement of the burr centre at time t (s), position in mm, radius in mm (<= 0: default),
/// and, when the file gives it, the shaft's unit axis from the burr towards the handle.
struct ToolPlacement {
  double t = 0.0;
  Vec3 center{};
  double radius = 0.0;
  bool hasAxis = false;
  Vec3 axis{0.0, 0.0, 1.0};
};

/// Reads a CSV with header `t,x,y,z` and an optional `radius` column (any column order; extra
/// columns ignored). The shaft may be given, as in device scripts (haptics/device.h), by the
/// columns `dx,dy,dz` (a direction) or `qw,qx,qy,qz` (the handpiece's rotation from its home pose
/// along +z), with the same rules (shaftColumnsProblem, shaftAxisOfUnitQuaternion,
/// unitShaftDirection). Throws InputError "FILE:LINE: problem" on a missing column, a
/// non-number, NaN/inf, a negative radius, a bad shaft, time going backwards, or an empty path.
std::vector<ToolPlacement> readToolPathCsv(const std::string& file);

/// The optional shaft columns of a CSV header, shared by tool paths and device scripts: the
/// problem with a header that has `nDirection` of dx,dy,dz and `nRotation` of qw,qx,qy,qz, or ""
/// when there is none (each set comes whole or not at all, and not both sets).
std::string shaftColumnsProblem(int nDirection, int nRotation);
/// R(q) * (0,0,1) for the rotation q = (w,x,y,z), normalised first; +z for a zero or non-finite q.
Vec3 shaftAxisOfRotation(double w, double x, double y, double z);
/// The shaft axis of a row's `qw,qx,qy,qz`; `problem` is set (else cleared) when |q| is not within
/// 1e-3 of 1.
Vec3 shaftAxisOfUnitQuaternion(double w, double x, double y, double z, std::string& problem);
/// A row's `dx,dy,dz` made unit; `problem` is set (else cleared) when it is zero.
Vec3 unitShaftDirection(const Vec3& d, std::string& problem);

/// Capsules swept between consecutive placements (a sphere for a single placement). Segments
/// longer than maxSegmentMm are split so that each capsule's length is at most that. Placements
/// with radius <= 0 take defaultRadius.
std::vector<Capsule> sweepCapsules(const std::vector<ToolPlacement>& path, double defaultRadius,
                                   double maxSegmentMm);

/// The shaft's unit axis at the end of each capsule of sweepCapsules(path, r, maxSegmentMm), the
/// axes of a segment's two placements blended linearly and made unit (the end's where they are
/// opposite); empty when no placement has an axis (hasAxis), as in a file without shaft columns.
std::vector<Vec3> sweepCapsuleAxes(const std::vector<ToolPlacement>& path, double maxSegmentMm);

}  // namespace tetdrill::core
