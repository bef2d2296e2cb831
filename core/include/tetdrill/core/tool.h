// SPDX-License-Identifier: AGPL-3.0-or-later
// The drilling instrument: a spherical burr on a cylindrical shaft, sampled with points (§3.2).
#pragma once
#include <cstdint>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

/// A sample point on the tool surface (§3.2): position, a-flag (eroding part), radius of its
/// sphere of action, i-flag (currently interacting with the mesh).
struct SamplePoint {
  Vec3 position{};
  Vec3 previousPosition{};   ///< where it was at the previous collision step (passive tracking)
  double radius = 0.0;       ///< sphere of action (the burr radius for the active point, 0 passive)
  bool active = false;       ///< a-flag
  bool interacting = false;  ///< i-flag
};

/// Tool geometry. Defaults describe a 2 mm burr on a 40 mm shaft.
struct ToolParams {
  double burrRadiusMm = 2.0;     ///< 0.5..5 mm (InputError otherwise)
  double shaftRadiusMm = 0.0;    ///< <= 0: 0.4 * burr radius
  double shaftLengthMm = 40.0;   ///< from the burr centre along the axis
  double sampleSpacingMm = 2.0;  ///< distance between rings of passive points along the shaft
  int pointsPerRing = 4;         ///< passive points around the shaft at each ring
};

/// The tool: sample point 0 is the burr's single active point (its centre, radius = burr radius);
/// the others are passive points on the shaft surface. The axis points from the burr to the handle.
class Tool {
 public:
  /// Throws InputError when the burr radius is outside 0.5..5 mm or a parameter is not positive.
  explicit Tool(ToolParams params = {});

  /// Moves the tool: burr centre and shaft axis (normalised here; a zero axis keeps the old one).
  /// The previous positions of the sample points are kept for passive tracking.
  void setPose(const Vec3& burrCentre, const Vec3& axis);
  /// Places the tool without a sweep (previous position = current), e.g. at start-up.
  void resetPose(const Vec3& burrCentre, const Vec3& axis);

  [[nodiscard]] const ToolParams& params() const { return params_; }
  [[nodiscard]] double burrRadius() const { return params_.burrRadiusMm; }
  [[nodiscard]] const Vec3& burrCentre() const { return samples_[0].position; }
  [[nodiscard]] const Vec3& axis() const { return axis_; }
  [[nodiscard]] std::vector<SamplePoint>& samples() { return samples_; }
  [[nodiscard]] const std::vector<SamplePoint>& samples() const { return samples_; }
  /// The burr swept from its previous to its current centre (input to HierarchicalMesh::erode).
  [[nodiscard]] Capsule sweptBurr() const;

 private:
  void place(const Vec3& centre, const Vec3& axis, bool keepPrevious);

  ToolParams params_;
  Vec3 axis_{0.0, 0.0, 1.0};
  std::vector<SamplePoint> samples_;
  std::vector<Vec3> localOffsets_;  ///< passive points: (along axis, around u, around v)
};

}  // namespace tetdrill::core
