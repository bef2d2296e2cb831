// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill compare`: a trainee's cavity against an expert's (issue 12, for educators). Both
// cavities are what two `tetdrill drill -o` runs removed from the same original bone mesh: the
// original's volume minus the remaining sub-tets of the drilled VTU (cell data root_id,
// node_index, depth tie each sub-tet to its root; every sub-tet is checked to lie exactly where
// the original puts it). Overlap (Dice) on a voxel grid over the cavities, volumes exact from
// the sub-tets, surface distances (95 % Hausdorff) between the cavities' voxel surfaces. mm, the
// meshes' frame (LPS for meshes made from CT).
#pragma once
#include <array>
#include <cstddef>
#include <filesystem>
#include <string>

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::io {

/// Parameters of compareCavities.
struct CavityCompareParams {
  /// Voxel edge (mm) of the overlap grid; 0 chooses about 10^6 voxels over the cavities' box.
  double voxelMm = 0.0;
};

/// What compareCavities measured. A is the reference of the signed differences (B - A).
struct CavityComparison {
  double volumeAMm3 = 0.0;             ///< removed volume of A, exact (original - remaining)
  double volumeBMm3 = 0.0;             ///< removed volume of B, exact
  double volumeDifferenceMm3 = 0.0;    ///< B - A
  double volumeDifferencePercent = 0;  ///< (B - A) / A * 100
  double dice = 0.0;                   ///< 2 |A and B| / (|A| + |B|) on the voxel grid
  double hausdorff95Mm = 0.0;   ///< max of the two directed 95th percentiles of surface distance
  double hausdorffMaxMm = 0.0;  ///< the plain (100 %) symmetric Hausdorff distance
  double meanSurfaceDistanceMm = 0.0;  ///< mean over both surfaces' points (symmetric)
  double voxelMm = 0.0;                ///< voxel edge used
  std::array<std::size_t, 3> gridSize{0, 0, 0};
  std::size_t voxelsA = 0, voxelsB = 0, voxelsBoth = 0;
  /// Surface of cavity A (voxel boundary, marching cubes at 0.5) with point data "distance_mm":
  /// the unsigned distance of each point to the surface of cavity B.
  vtkSmartPointer<vtkPolyData> surfaceA;
  vtkSmartPointer<vtkPolyData> surfaceB;  ///< the same for B (distances to A's surface)
};

/// Compares the cavities of two drilled VTUs of `original` (a validated root mesh, as
/// readTetMesh gives; `originalName` names it in messages). Throws InputError (one line, naming
/// the file) when a file is not a drilled VTU, its sub-tets do not belong to the original, or
/// a cavity is empty.
CavityComparison compareCavities(const core::TetMesh& original, const std::string& originalName,
                                 const std::filesystem::path& a, const std::filesystem::path& b,
                                 const CavityCompareParams& params = {});

}  // namespace tetdrill::io
