// SPDX-License-Identifier: AGPL-3.0-or-later
// A signed distance field on a regular grid (mm, patient frame LPS): negative inside the
// structure, positive outside. Built once at load time (io computes the values with ITK's
// Maurer distance map) and immutable afterwards, so any number of threads (collision, haptic
// loop) may sample it at the same time without locks; sampling never allocates.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

/// Geometry of the grid of a DistanceField, ITK's convention: the centre of sample (i,j,k) is at
/// origin + direction * (spacing .* (i,j,k)).
struct FieldGrid {
  std::array<std::size_t, 3> size{0, 0, 0};  ///< samples along i, j, k (i fastest in memory)
  std::array<double, 3> spacing{1, 1, 1};    ///< mm between samples along i, j, k
  Vec3 origin{0, 0, 0};                      ///< centre of sample (0,0,0), mm (LPS)
  /// Row-major 3x3 matrix whose COLUMNS are the unit directions of the i, j, k axes.
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};
};

/// Value and gradient of the field at a point.
struct DistanceSample {
  double distanceMm = 0.0;  ///< signed distance, mm (< 0 inside)
  Vec3 gradient{};          ///< d distance / d position (unit length where the field is exact)
};

/// Immutable signed distance field with trilinear sampling.
///
/// Points outside the grid take the value at the nearest point of the grid's box plus the
/// distance to that point: an upper bound of the true distance (exact inside the box), which is
/// why io pads the box around a structure by more than any warning distance.
class DistanceField {
 public:
  DistanceField() = default;
  /// Takes the grid and size[0]*size[1]*size[2] values (mm). Throws InputError when the sizes do
  /// not match, a size is 0, a spacing is not positive or the direction is singular.
  DistanceField(FieldGrid grid, std::vector<float> valuesMm);

  [[nodiscard]] const FieldGrid& grid() const { return grid_; }
  [[nodiscard]] const std::vector<float>& values() const { return values_; }
  [[nodiscard]] bool empty() const { return values_.empty(); }

  /// Signed distance at p (mm), trilinear.
  [[nodiscard]] double distance(const Vec3& p) const { return sample(p).distanceMm; }
  /// Signed distance and its gradient (of the trilinear interpolant, in mm/mm) at p.
  [[nodiscard]] DistanceSample sample(const Vec3& p) const;
  /// Continuous grid index of a physical point.
  [[nodiscard]] Vec3 toIndex(const Vec3& p) const;
  /// Physical point of a continuous grid index.
  [[nodiscard]] Vec3 toPhysical(const Vec3& ijk) const;

 private:
  FieldGrid grid_;
  std::vector<float> values_;
  std::array<double, 9> indexFromPhysical_{};  ///< inverse of direction * diag(spacing)
};

}  // namespace tetdrill::core
