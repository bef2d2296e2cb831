// SPDX-License-Identifier: AGPL-3.0-or-later
// Real bones in bench_erosion (issue 10): the benchmark case (mesh, material box, dMax, stroke),
// the case read from a mesh file (`tetdrill mesh` output: the Philips skull base, the femur) with a
// stroke over and into its surface, and what scoring against a bone needs beyond the box: which
// points lie in the bone, and the exact reference volume, the swept capsules clipped by the mesh,
// by the same adaptive octree as the box (sweptVolumeIn, erosion_reference.h). mm throughout.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "erosion_reference.h"
#include "oracle_geometry.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::bench {

/// Point-in-bone and distance-to-the-bone-surface queries inside a region of interest (the
/// stroke's box): the mesh's tets and its boundary triangles binned on uniform grids.
class BoneRegion {
 public:
  /// reach: distances beyond it are reported as reach (a valid lower bound for octree tests).
  BoneRegion(const core::TetMesh& mesh, const Vec3& lo, const Vec3& hi, double reach);
  /// Whether p lies in a tet of the mesh (closed).
  [[nodiscard]] bool inside(const Vec3& p) const;
  /// min(distance from p to the mesh boundary, reach).
  [[nodiscard]] double surfaceDistanceAtMostReach(const Vec3& p) const;
  [[nodiscard]] const Vec3& lo() const { return lo_; }
  [[nodiscard]] const Vec3& hi() const { return hi_; }

 private:
  [[nodiscard]] bool cellOf(const Vec3& p, std::size_t& idx) const;
  Vec3 lo_{}, hi_{};
  double reach_ = 0.0;
  double cell_ = 0.5;
  std::array<int, 3> dims_{};
  std::vector<std::array<Vec3, 4>> tets_;
  std::vector<std::array<Vec3, 3>> tris_;
  std::vector<std::vector<std::uint32_t>> tetCells_, triCells_;
};

/// Volume of (union of balls of radius r along the polyline) inside the bone, by the adaptive
/// octree of sweptVolumeIn over the region's box: a cell is taken whole when it is provably
/// inside or outside the swept set and farther from the bone surface than its half diagonal
/// (then its centre says whether it is bone); a finest cell (<= hMin) counts by its centre.
double sweptVolumeInBone(const PolylineDistance& dist, double r, const BoneRegion& bone,
                         double hMin);

/// One benchmark case: the root mesh, the material box (the mesh's bounding box), dMax, the 1 kHz
/// stroke, and for a bone (a mesh file) its name as read.
struct Case {
  std::string name;
  core::TetMesh mesh;
  Vec3 lo{}, hi{};
  int dMax = 0;
  std::vector<Vec3> stroke;
  bool bone = false;  // scored against the mesh, not the box
};

#ifdef TETDRILL_BENCH_HAS_IO
/// A root mesh from a file. The stroke runs along the mesh's longer horizontal axis (the parallel
/// line within the middle half whose bone top is highest on average), 60 mm long with a +-2.5 mm
/// sway, 0.6 to 1.4 mm under the local top of the bone (the highest boundary vertex within about
/// 1.5 mm across): over and into its surface. dMax: given, else the one whose mean sub-tet edge
/// is nearest 50 um.
Case fileCase(const std::string& path, int dMax);
#endif

}  // namespace tetdrill::bench
