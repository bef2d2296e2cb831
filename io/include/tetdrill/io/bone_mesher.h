// SPDX-License-Identifier: AGPL-3.0-or-later
// From a bone label map to a tetrahedral mesh: VTK surface (discrete flying edges, windowed-sinc
// smoothing, decimation), checks, TetGen (libtet) volume meshing, per-tet CT density.
// Reentrant: every call owns its data; safe to run on a worker thread.
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/segmentation.h"

namespace tetdrill::io {

/// TetGen switches, as numbers. Defaults: -Yq1.5/12 (surface kept, radius-edge ratio 1.5, min
/// dihedral 12 deg), no volume bound.
struct TetGenParams {
  double quality = 1.5;          ///< radius-edge ratio bound (TetGen -q); <= 0 turns -q off
  double minDihedralDeg = 12.0;  ///< minimum dihedral angle TetGen aims for (-q.../angle)
  double maxTetVolume = 0.0;     ///< mm^3 (TetGen -a); 0 = no bound
  /// Keep the surface triangles as they are (TetGen -Y: no Steiner points on the boundary).
  /// Default on: marching-cubes surfaces have tiny triangles that TetGen would otherwise refine
  /// around, multiplying the tet count and the time by 10..50.
  bool preserveSurface = true;
  /// TetGen -O: mesh optimization level 0..10 (flips, smoothing, vertex insertion); 0 = TetGen's
  /// default (2), no switch written.
  int optimizationLevel = 0;
  /// TetGen -o/: the largest dihedral angle the optimization aims for, degrees; 0 = TetGen's
  /// default (165), no switch written.
  double maxDihedralDeg = 0.0;
};

/// Parameters of meshBone. Defaults give a mesh of about 10^4..10^5 tets for a skull base.
///
/// Surface: the bone mask is blurred (Gaussian) and its 0.5 level set extracted with VTK's
/// flying edges on an isotropic grid whose spacing is chosen so that the surface has about
/// `targetTriangles` triangles (a level set is closed, manifold and free of self-intersections by
/// construction, which decimating a staircase surface is not), then smoothed with VTK's
/// windowed-sinc filter and decimated to the target. Retries (maxAttempts): 2nd attempt without
/// windowed-sinc smoothing, 3rd without decimation, later ones with half the target each time.
struct MeshingParams {
  /// The surface is extracted at about this many triangles (>= 100). Default 20000.
  int targetTriangles = 20000;
  /// Gaussian blur of the mask before the level set (anti-aliasing), standard deviation in units
  /// of the largest voxel spacing of the label map (default 0.6). The marching grid spacing is
  /// never below the smallest voxel spacing.
  double blurSigma = 0.6;
  /// Windowed-sinc smoothing of the level set: iterations (0: off) and pass band (0..2,
  /// smaller = smoother). Defaults 10 and 0.1.
  int smoothingIterations = 10;
  double smoothingPassBand = 0.1;
  /// Extract at `oversampling` times the triangle target, then decimate (VTK quadric decimation)
  /// to the target (collapses tiny marching-cubes triangles; may break manifoldness, which the
  /// check catches). Default 1 = off.
  double oversampling = 1.0;
  TetGenParams tetgen;
  /// Attempts in all before giving up with ProcessingError (default 3, see above).
  int maxAttempts = 3;
};

/// Seconds spent in one stage.
struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

/// Numbers of a meshing run (the stats JSON of `tetdrill mesh`).
struct MeshingStats {
  std::size_t boneVoxels = 0;
  std::size_t surfaceTriangles = 0;  ///< triangles of the surface given to TetGen
  std::size_t tets = 0;
  std::size_t points = 0;
  double minDihedralDeg = 0.0;
  double volumeMm3 = 0.0;
  int attempts = 0;
  std::vector<StageTime> stages;
  std::vector<std::string> notes;  ///< retries and what failed, one line each
};

/// Result of meshBone: tets (density = mean HU), their boundary surface, numbers.
struct MeshingResult {
  core::TetMesh mesh;
  core::SurfaceMesh surface;  ///< boundary faces of `mesh`, outward; rootId = owning tet
  MeshingStats stats;
};

/// Progress report: stage name ("surface", "smoothing", "decimation", "check", "tetgen",
/// "density") and the fraction of the whole run done (0..1).
using ProgressCallback = std::function<void(std::string_view stage, double fraction)>;

/// Meshes the bone of `labels` (from segmentBone on `ct`). Density is sampled from `ct`.
/// Cancellable between stages through `cancel` (throws io::Cancelled, see cancel.h). Throws
/// ProcessingError (one line, what failed in each attempt) when no attempt gives a mesh.
MeshingResult meshBone(const CtVolume& ct, const LabelMap& labels, const MeshingParams& params = {},
                       const ProgressCallback& progress = {},
                       const std::atomic<bool>* cancel = nullptr);

/// Surface of the label map (value 1) as described at MeshingParams, in the patient frame,
/// oriented outward. `stats` (may be null) receives the marching grid spacing (mm).
core::SurfaceMesh extractBoneSurface(const LabelMap& labels, const MeshingParams& params,
                                     double* gridSpacing = nullptr);

/// Why a surface cannot bound a volume: "" when it is closed, 2-manifold, consistently oriented
/// and free of degenerate triangles; else one line naming the first problem.
std::string checkClosedManifold(const core::SurfaceMesh& surface);

/// Tetrahedralizes the volume bounded by a closed surface with TetGen (-p, quality/volume from
/// params). Regions enclosed by inner shells get material = region number (TetGen -A, 1-based);
/// the outermost region is material 1. Throws InputError when TetGen rejects the surface
/// (self-intersection, tiny features: TetGen's own diagnosis in the message, when it printed one)
/// and ProcessingError when the TetGen process cannot be run or hand back its result. TetGen runs
/// in a child process (it crashes on some failures); raising `cancel` kills it (io::Cancelled).
core::TetMesh tetrahedralizeSurface(const core::SurfaceMesh& surface, const TetGenParams& params,
                                    const char* what = "surface",
                                    const std::atomic<bool>* cancel = nullptr);

/// Per-tet density: mean HU of the CT voxels whose centres lie inside the tet; a tet holding no
/// voxel centre gets the trilinear HU at its centroid.
void assignDensity(core::TetMesh& mesh, const CtVolume& ct);

/// Smallest dihedral angle of all tets, degrees.
double minDihedralAngleDeg(const core::TetMesh& mesh);

/// Histogram of the dihedral angles of all tets (6 per tet): bin b counts angles in
/// [b * binDeg, (b + 1) * binDeg), the last bin includes 180.
std::vector<std::size_t> dihedralHistogram(const core::TetMesh& mesh, double binDeg = 5.0);

/// Largest ratio of circumradius to shortest edge over all tets (TetGen -q bounds it; the
/// regular tet has sqrt(6)/4 = 0.612). Infinity for a flat tet; 0 for a mesh without tets.
double maxRadiusEdgeRatio(const core::TetMesh& mesh);

/// Boundary faces of a tet mesh (faces used by one tet), oriented outward; rootId = tet.
core::SurfaceMesh boundarySurface(const core::TetMesh& mesh);

}  // namespace tetdrill::io
