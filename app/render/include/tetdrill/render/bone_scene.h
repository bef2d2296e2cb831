// SPDX-License-Identifier: AGPL-3.0-or-later
// The VTK scene of the drilled bone, shared by `tetdrill render` and tetdrill-gui: the visible
// surface of a HierarchicalMesh (updated per changed root), the drill, lights and camera presets.
// BoneScene owns the parts; each lives in its own file: surface_shading (the normals, no VTK),
// chunked_surface (the chunk actors and their per-root triangle cache), drill_actor and
// camera_presets.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/drill_actor.h"

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

class vtkRenderer;
class vtkProp;

namespace tetdrill::render {

/// Smoothed poly data for a triangle surface whose normals depend on its neighbourhood: points
/// merged exactly, then one point per triangle corner with the area-weighted normal of the
/// triangles around the vertex that lie within 60 degrees of the corner's own triangle. (The
/// scene itself shades per triangle, see doc/01-architecture.md, so that it can re-extract
/// parts of roots.)
vtkSmartPointer<vtkPolyData> smoothedSurface(const core::SurfaceMesh& surface);

/// Timings and sizes of the last surface update (stats dock, benchmarks).
struct SurfaceUpdateInfo {
  double milliseconds = 0.0;      ///< wall time of the update
  std::size_t rebuiltChunks = 0;  ///< chunks whose polydata was rebuilt (splits included)
  std::size_t triangles = 0;      ///< triangles of the whole surface after the update
};

/// Work counts of the surface updates since setMesh() (benchmarks: what the smooth cut adds to
/// the exact faces, issue 16). Counting only: the surface is the same with or without them.
struct SurfaceWorkCounts {
  std::size_t shadedTriangles = 0;   ///< triangles extracted and shaded (all modes)
  std::size_t cornerLookups = 0;     ///< smooth corners looked up in the per-root cache
  std::size_t projections = 0;       ///< smooth corners projected (misses and in place)
  std::size_t droppedInside = 0;     ///< cached corners dropped inside a new capsule
  std::size_t projectedInPlace = 0;  ///< cached corners within a guard, projected again
  std::size_t movedInPlace = 0;      ///< of those, whose shown position changed
  /// Exact faces: cut-face corners looked up in the per-root cache of their capsule normals
  std::size_t exactCornerLookups = 0;
  /// Cut triangles shaded again in place (a corner's normal or position changed, the triangles
  /// stayed), without re-extracting their cells (ChunkedSurface::invalidateSmooth)
  std::size_t reshadedInPlace = 0;
};

/// The renderer and the actors of one view of the drilled bone.
///
/// The surface is split into spatial chunks of root tets (about `rootsPerChunk` each), one actor
/// per chunk. After an erosion step only the chunks holding a changed root are rebuilt (STYLE.md:
/// renderers rebuild only what changed), which keeps the update cost proportional to the burr's
/// footprint. Points are not merged: every triangle has its own 3 corners, and their normals
/// depend on the triangle alone (surface_shading.h). Triangles of the original surface
/// interpolate the smoothed normals of their root face's corners (creases above 60 degrees kept
/// sharp); triangles exposed by erosion take the normal of the capsule that cut them, which fixes
/// the paper's drawback (§4: "each face is flat shaded ... the appearance is jagged").
class BoneScene {
 public:
  BoneScene();
  ~BoneScene();
  BoneScene(const BoneScene&) = delete;
  BoneScene& operator=(const BoneScene&) = delete;

  /// The renderer to add to a render window (owned by the scene).
  [[nodiscard]] vtkRenderer* renderer() const;

  /// Shows the whole visible surface of `mesh` (rebuilds every chunk). rootsPerChunk 0 chooses
  /// automatically (about 32, at least min(roots, 16) chunks). The mesh must outlive the
  /// next updateRoots() call; the scene keeps no pointer to it.
  void setMesh(const core::HierarchicalMesh& mesh, std::size_t rootsPerChunk = 0);
  /// Re-extracts the changed parts of `changedRoots` (StepResult::changedRoots; with
  /// `changedCells`, StepResult::changedCells, only those render cells, else the whole roots)
  /// and re-assembles the chunks holding them.
  SurfaceUpdateInfo updateRoots(const core::HierarchicalMesh& mesh,
                                std::span<const std::uint32_t> changedRoots,
                                std::span<const std::uint64_t> changedCells = {});
  /// New triangles of some render cells of one root, extracted elsewhere (a device session's
  /// collision thread, haptics::StepSurface): exact corners and barycentrics.
  struct RootCells {
    std::uint32_t root = 0;
    std::uint64_t cells = 0;  ///< the cells extracted (core::kAllRenderCells: the whole root)
    std::span<const core::VisibleTriangle> triangles;
    /// Of them, those the mesh changed in (the rest only may hold smooth corners that the new
    /// capsules move: haptics::StepSurface::Root::changed).
    std::uint64_t changed = core::kAllRenderCells;
  };
  /// updateRoots() for a mesh this thread may not read: the cells of each entry are replaced by
  /// its triangles, in order (a root may come several times), then the chunks holding them are
  /// re-assembled once and split when large. The same path as updateRoots() from there on:
  /// only the changed cells are shaded, with the core's barycentrics. With smooth cuts, the same
  /// per-corner cache: of the cells that did not change, only those holding corners the new
  /// capsules move are shaded again (the entries must carry them: rootsNearCopy()). Record the
  /// steps' capsules (addErodedCapsule) before.
  SurfaceUpdateInfo updateCellsFrom(std::span<const RootCells> changes);
  /// The render cells a new capsule's smooth cut may move (SurfaceShading::rootsNear) as a
  /// function safe on another thread (it copies the root geometry; empty with smooth cuts off),
  /// for a device session's collision thread (haptics::SimulatorConfig::moreRenderCells).
  [[nodiscard]] std::function<void(const core::Capsule&, std::vector<std::uint32_t>&,
                                   std::vector<std::uint64_t>&)>
  rootsNearCopy() const;
  /// Shows a fixed surface (a .vtp file) instead of a mesh, one chunk, with point normals from
  /// vtkPolyDataNormals (same feature angle, orientation made consistent).
  void setStaticSurface(vtkPolyData* surface);
  /// Removes the surface.
  void clearSurface();

  /// Records a capsule that eroded the mesh, before the updateRoots() call that shows its cut:
  /// vertices on its boundary are shaded with its normal (smooth craters, not jagged facets).
  void addErodedCapsule(const core::Capsule& capsule);
  /// Forgets all but the first `count` recorded capsules (undo, reset); call before setMesh().
  void truncateErodedCapsules(std::size_t count);
  [[nodiscard]] std::size_t erodedCapsuleCount() const;
  /// The capsules recorded so far, oldest first (saved with sessions).
  [[nodiscard]] std::span<const core::Capsule> erodedCapsules() const;

  /// True cut surfaces (issue 16, on by default): the cut's corners are shown on the swept
  /// capsules (SurfaceShading::setSmoothCuts); off shows the exact sub-tet faces. Call before
  /// setMesh() (which re-extracts everything).
  void setSmoothCuts(bool on);
  [[nodiscard]] bool smoothCuts() const;

  /// Number of triangles shown.
  [[nodiscard]] std::size_t triangleCount() const;
  /// Smooth cut corners projected so far (cache misses, see ChunkedSurface::invalidateSmooth).
  [[nodiscard]] std::size_t smoothProjections() const;
  /// The work counts of the updates since setMesh().
  [[nodiscard]] SurfaceWorkCounts workCounts() const;
  /// Render cells whose smooth corners a new capsule moved but that no updateCellsFrom() entry
  /// carried, so they still show the old positions (0 with entries from rootsNearCopy()).
  [[nodiscard]] std::size_t staleSmoothCells() const;
  /// For tests: guards of smooth corners cached from now on are shifted by `mm` (negative: too
  /// small, the cache goes stale).
  void setSmoothGuardSlack(double mm);
  /// For tests (the corner memos of the smooth cut, SurfaceShading::CornerMemo): false shades
  /// every triangle without them, as the exact faces are shaded (the same surface bit for bit).
  void setSmoothCornerMemos(bool on);
  /// For tests and benchmarks (ChunkedSurface::setReshadeInPlace): false re-extracts the cells
  /// of every cached corner whose normal or position a new capsule changes, rather than shading
  /// the cut triangles using it again in place (the same surface bit for bit).
  void setSmoothReshadeInPlace(bool on);
  /// For tests (negative control of the rim, SurfaceShading::setRimFromCutFaces): false keeps
  /// the corners on the original surface outside the swept region in place, rim or not. Call
  /// before setMesh().
  void setSmoothRimFromCutFaces(bool on);
  /// For tests (negative control, SurfaceShading::setOrientFolds): false keeps the winding of a
  /// folded smooth triangle (it shows dark). Call before setMesh().
  void setSmoothOrientFolds(bool on);
  /// Bounds of the surface (xmin,xmax,ymin,ymax,zmin,zmax); all zero when empty.
  [[nodiscard]] std::array<double, 6> bounds() const;
  /// The surface actors, for picking. They change with setMesh() and when updateRoots() splits
  /// a chunk that grew large: refresh pick lists after either.
  [[nodiscard]] std::vector<vtkProp*> surfaceProps() const;

  /// Places the drill (burr sphere, shaft and handle) and shows it.
  void setDrill(const DrillPose& pose);
  /// Shows or hides the drill.
  void setDrillVisible(bool visible);
  [[nodiscard]] bool drillVisible() const;

  /// Frames the surface from a preset direction (the bounds of the surface, not of the drill).
  void applyCamera(CameraPreset preset);
  /// Where the camera is and how it is turned (to place the handpiece, pick the front side).
  [[nodiscard]] CameraFrame cameraFrame() const;

  /// The last update's timing.
  [[nodiscard]] const SurfaceUpdateInfo& lastUpdate() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tetdrill::render
