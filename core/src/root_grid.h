// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: which roots a step must classify (paper §3.2 finds them with the spatial hash
// of [THM*03]). A dense uniform grid over the roots' bounding boxes, built once.
//
// Why not core::SpatialHash: the roots never change, so a grid stored as two flat arrays (CSR
// offsets per cell, root ids) answers a query with no hashing, no bucket collisions and no
// per-bucket vectors; SpatialHash is built for boxes that are inserted and removed as erosion
// goes (the border tets of the contact model). The grid also lists every root of the cells a
// query box meets (a superset of the overlapping boxes, filtered by the exact classification
// after it); SpatialHash filters by box overlap, so switching would change which roots a step
// classifies, and the outputs are required to stay byte-identical.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core::hierarchy {

class RootGrid {
 public:
  // About one root box per cell, at most 128 cells a side.
  void build(const TetMesh& mesh);
  // The roots (ascending) listed in the cells met by the bounding box of the capsule
  // [a, b] dilated by radius. Not thread-safe (mark stamps).
  void near(const Vec3& a, const Vec3& b, double radius, std::vector<std::uint32_t>& out);

 private:
  void cellRange(const std::array<Vec3, 2>& box, std::array<int, 3>& c0,
                 std::array<int, 3>& c1) const;

  Vec3 lo_{};
  double cell_ = 1.0;
  std::array<int, 3> dims_{0, 0, 0};
  std::vector<std::uint32_t> start_;  // per cell, CSR offsets into roots_
  std::vector<std::uint32_t> roots_;
  std::vector<std::uint32_t> stamp_;  // per root: last query that listed it
  std::uint32_t stampNow_ = 0;
};

}  // namespace tetdrill::core::hierarchy
