// SPDX-License-Identifier: AGPL-3.0-or-later
// The erosion engine: one subdivision Hierarchy per root tet, the frontier, the v_list, visible
// faces kept up to date by the paper's Erase/Refine rules (§2.1), sphere/capsule erosion (§3.2).
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

/// The eroding part of the tool swept over one step: the segment [a, b] dilated by `radius`
/// (a sphere when a == b). Millimetres, same frame as the mesh.
struct Capsule {
  Vec3 a{};
  Vec3 b{};
  double radius = 1.0;
};

/// Parameters of the erosion engine. Defaults are what `tetdrill drill` uses.
struct ErosionParams {
  /// Deepest refinement level (root = 0). 0..20; node indices are 64-bit.
  int dMax = 5;
  /// A node whose largest face area is below aMin (mm^2) is not refined further (0: only dMax).
  double aMin = 0.0;
  /// Depth up to which the Tree Table is precomputed; deeper nodes compute the same data from
  /// their path.
  int treeTableDepth = 4;
};

/// Material resistance (haptics issue, off for the kinematic `drill` command): the energy an
/// erosion step may spend. Erasing a node of volume V (mm^3) in a root of density rho (HU) costs
/// V * specificEnergy * max(rho, minDensityHu) / 1000 (J); unspent energy carries over.
struct ErosionBudget {
  double energyJ = 0.0;                 ///< energy delivered this step (in: added; out: left)
  double specificEnergyJPerMm3 = 0.05;  ///< J/mm^3 at 1000 HU
  double minDensityHu = 100.0;          ///< floor so that soft, low-HU tets still cost something
};

/// What one erosion step did.
struct StepResult {
  std::vector<std::uint32_t>
      changedRoots;  ///< root tets whose frontier or visibility changed, sorted
  double removedVolumeMm3 = 0.0;
  std::uint64_t erasedNodes = 0;
  std::uint64_t refinedNodes = 0;
};

/// Visible surface: the exposed parts of the visible faces of the frontier, as triangles oriented
/// outward (counter-clockwise seen from outside the material). Points are merged exactly (a
/// sub-tet vertex shared by several roots is one point). mm.
struct SurfaceMesh {
  std::vector<double> points;  ///< x,y,z,...
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> rootId;  ///< per triangle: the root tet it belongs to
};

/// Remaining material: every non-erased leaf of every hierarchy, points merged exactly.
struct SubTetMesh {
  std::vector<double> points;
  std::vector<std::array<std::uint32_t, 4>> tets;  ///< positively oriented
  std::vector<std::uint32_t> rootId;
  std::vector<std::uint8_t> depth;
  std::vector<std::uint64_t> nodeIndex;  ///< index within its root's hierarchy
  std::vector<float> density;            ///< root's density, HU
};

/// Counters (stats JSON of `tetdrill drill`).
struct HierarchyStats {
  std::uint64_t nodes = 0;         ///< instantiated nodes, roots included
  std::uint64_t leaves = 0;        ///< frontier nodes, erased or not
  std::uint64_t liveLeaves = 0;    ///< non-erased leaves (the v_lists)
  std::uint64_t visibleFaces = 0;  ///< faces of live leaves whose visible bit is set
  std::uint64_t bytes = 0;  ///< every container of the hierarchies and v_lists (not the Tree Table)
  double bytesPerNode = 0.0;
};

/// Connected components of the remaining material (through shared, covered faces).
struct FragmentReport {
  std::vector<double> volumesMm3;  ///< one per component, largest first
};

/// Root tets plus their hierarchies. Value semantics: copying gives an independent snapshot
/// (used for undo).
class HierarchicalMesh {
 public:
  /// Takes a validated, positively oriented mesh (validateAndOrient). Throws InputError when
  /// params are out of range.
  explicit HierarchicalMesh(TetMesh mesh, ErosionParams params = {});
  HierarchicalMesh(const HierarchicalMesh&);
  HierarchicalMesh& operator=(const HierarchicalMesh&);
  HierarchicalMesh(HierarchicalMesh&&) noexcept;
  HierarchicalMesh& operator=(HierarchicalMesh&&) noexcept;
  ~HierarchicalMesh();

  [[nodiscard]] const TetMesh& rootMesh() const;
  [[nodiscard]] const Adjacency& adjacency() const;
  [[nodiscard]] const ErosionParams& params() const;

  /// Kinematic erosion (§3.2): refine nodes crossing the capsule down to dMax/aMin, Erase the
  /// leaves inside. A crossing leaf at the limit is erased iff its centroid is inside.
  StepResult erode(const Capsule& tool);
  /// Erosion with material resistance: as erode(), but erasing costs energy (see ErosionBudget);
  /// the nodes nearest the tool axis go first; budget->energyJ is left with what was not spent.
  StepResult erode(const Capsule& tool, ErosionBudget& budget);

  [[nodiscard]] double initialVolumeMm3() const;
  [[nodiscard]] double remainingVolumeMm3() const;
  [[nodiscard]] HierarchyStats stats() const;

  /// True when root r has at least one visible face (a border tet, for the spatial hash).
  [[nodiscard]] bool isBorderRoot(std::uint32_t root) const;
  /// Appends root r's exposed visible triangles to `out` (points not merged with other calls:
  /// each call appends its own points). For incremental rendering and collision.
  void appendVisibleTriangles(std::uint32_t root, SurfaceMesh& out) const;
  /// The whole visible surface, points merged.
  [[nodiscard]] SurfaceMesh visibleSurface() const;
  /// The remaining sub-tets, points merged.
  [[nodiscard]] SubTetMesh remainingSubTets() const;

  /// Fragments of remaining material; with minVolumeMm3 > 0, fragments smaller than that are
  /// erased (bone chips that came loose) and the erased volume is reported in `removed`.
  FragmentReport fragments(double minVolumeMm3 = 0.0, StepResult* removed = nullptr);

  /// Self-check for tests: for every instantiated node, the same-level neighbours found through
  /// the Tree Table equal those computed from the node's path (paper §2.1).
  [[nodiscard]] bool verifyTreeTable() const;

  /// Binary session state (mesh, params, hierarchies). load() throws InputError on a corrupt
  /// stream.
  void save(std::ostream& out) const;
  static HierarchicalMesh load(std::istream& in, const char* what = "session");

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tetdrill::core
