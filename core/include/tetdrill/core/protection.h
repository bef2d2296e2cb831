// SPDX-License-Identifier: AGPL-3.0-or-later
// Safe planning (`--protect`): the margin zones of structures at risk are undrillable. A
// Protection is given to a HierarchicalMesh (setProtection); the erosion then erases only
// sub-tets that lie entirely outside every margin zone (field(x) >= margin for every point x of
// the sub-tet), refines the ones it cannot prove so down to the deepest level and keeps them
// there, so the cut stops close to the margin. Immutable after construction: any number of
// threads may query it at once; queries never allocate.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "tetdrill/core/distance_field.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

/// The margin zones of a set of structures, with conservative tests against them.
class Protection {
 public:
  /// Protects the margin zone {x : field(x) < marginMm} of every structure. Throws InputError
  /// when a structure has no field or a margin <= 0 (as StructureMonitor does).
  explicit Protection(std::vector<Structure> structures);

  [[nodiscard]] const std::vector<Structure>& structures() const { return structures_; }

  /// A lower bound of structure s's field over the tet with corners p (mm): the larger of a
  /// Lipschitz bound at the centroid and the smallest grid sample of the cells that the tet's
  /// bounding box covers (the trilinear interpolant is a convex combination of those samples).
  [[nodiscard]] double fieldLowerBound(std::size_t s, const std::array<Vec3, 4>& p) const;
  /// An upper bound of structure s's field over the tet (Lipschitz bound at the centroid).
  [[nodiscard]] double fieldUpperBound(std::size_t s, const std::array<Vec3, 4>& p) const;

  /// True when the tet is certainly outside every margin zone (may be drilled); false when some
  /// point of it may lie within a margin ("maybe protected": refined, and kept at the limit).
  [[nodiscard]] bool isFree(const std::array<Vec3, 4>& p) const;
  /// Index of the first structure whose margin the tet may touch, -1 when it is free.
  [[nodiscard]] int blockingStructure(const std::array<Vec3, 4>& p) const;

  /// The Lipschitz constant used for structure s (mm/mm), measured on its grid samples.
  [[nodiscard]] double lipschitz(std::size_t s) const { return lipschitz_[s]; }

 private:
  std::vector<Structure> structures_;
  std::vector<double> lipschitz_;
  std::vector<std::array<double, 3>> indexPerMm_;  ///< index units per mm along each grid axis
};

/// Volume (mm^3) of the part of the tets that lies within structure s's margin zone
/// (field < margin), estimated by subdividing each tet that straddles the margin `depth` times
/// (1:8, midpoints) and testing the centroids of the smallest pieces; a tet whose bounds settle
/// it is counted whole or not at all. Tets given as in SubTetMesh (points x,y,z; 4 indices).
[[nodiscard]] double volumeWithinMarginMm3(const Protection& protection, std::size_t s,
                                           const std::vector<double>& points,
                                           const std::vector<std::array<std::uint32_t, 4>>& tets,
                                           int depth = 4);

}  // namespace tetdrill::core
