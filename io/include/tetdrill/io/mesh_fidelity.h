// SPDX-License-Identifier: AGPL-3.0-or-later
// How closely a bone mesh follows its CT: two-way distances between the CT's own iso-surface at
// the segmentation threshold and the mesh boundary, and the volume ratio. Independent of the
// mesher: the reference is VTK's flying edges on the raw HU voxels, largest connected piece.
#pragma once
#include <cstddef>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/ct_volume.h"

namespace tetdrill::io {

/// Distances (mm) from the vertices of one surface to the other surface (closest point on its
/// triangles).
struct DistanceStats {
  double mean = 0.0;
  double p95 = 0.0;
  double max = 0.0;
  double fractionBeyondVoxel = 0.0;  ///< share of vertices farther than the mean voxel spacing
  std::size_t samples = 0;
  core::Vec3 maxAt{0, 0, 0};  ///< vertex with the largest distance (mm, LPS)
};

/// Result of measureFidelity.
struct FidelityReport {
  DistanceStats isoToMesh;  ///< CT iso-surface vertices -> mesh boundary
  /// Mesh boundary vertices -> CT iso-surface, without the vertices beyond the CT's first and
  /// last voxel centres (where the bone leaves the field of view the iso-surface is open and the
  /// mesh closes half a voxel beyond it).
  DistanceStats meshToIso;
  double meanSpacingMm = 0.0;
  double meshVolumeMm3 = 0.0;
  double voxelVolumeMm3 = 0.0;  ///< the caller's reference volume (bone voxels x voxel volume)
  double volumeRatio = 0.0;     ///< meshVolumeMm3 / voxelVolumeMm3
  std::size_t isoTriangles = 0;
};

/// Measures `mesh` against the iso-surface of `ct` at `thresholdHu` (largest connected piece).
/// `voxelVolumeMm3` is the volume of the voxels >= threshold of the same component (what
/// segmentBone keeps: LabelMap::boneVoxels x voxel volume). Throws InputError when the CT has no
/// iso-surface at the threshold or the mesh is empty.
FidelityReport measureFidelity(const CtVolume& ct, double thresholdHu, const core::TetMesh& mesh,
                               double voxelVolumeMm3);

/// The same for a bone given by its boundary (oriented outward, e.g. the visible surface of a
/// carved hierarchy, T-junctions allowed) and its volume (mm^3).
FidelityReport measureFidelity(const CtVolume& ct, double thresholdHu,
                               const core::SurfaceMesh& boundary, double meshVolumeMm3,
                               double voxelVolumeMm3);

}  // namespace tetdrill::io
