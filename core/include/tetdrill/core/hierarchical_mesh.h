// SPDX-License-Identifier: AGPL-3.0-or-later
// The erosion engine: one subdivision Hierarchy per root tet, the frontier, the v_list, visible
// faces kept up to date by the paper's Erase/Refine rules (§2.1), sphere/capsule erosion (§3.2).
#pragma once
#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "tetdrill/core/carve.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {

class Protection;  // protection.h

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
  /// Incremental erosion: a plain step skips the nodes that the previous step's capsule already
  /// decided (doc/02-erosion.md). Same result either way, byte for byte; false walks every node
  /// again (the reference that tests compare against).
  bool incremental = true;
  /// Threads of a plain erosion step (1..64): the roots near the tool are planned in parallel on a
  /// small persistent pool, read-only, then applied serially in root order, so the result is byte
  /// for byte the same for any count. Not saved (a loaded session erodes on 1 thread). The budget
  /// step (material resistance) stays serial.
  int threads = 1;
  /// Incremental erosion only: the plane skip (doc/02-erosion.md, "Cached separating planes").
  /// A node whose cached plane still separates what it holds from the tool is not visited. Same
  /// result either way, byte for byte; false keeps only the sweep skip (for tests).
  bool planeSkip = true;
  /// Test hook, must stay 0: added (mm) to the level of every plane the skip caches. A positive
  /// value makes the skip unsafe, which the equivalence tests must catch.
  double planeTestSlackMm = 0.0;
};

/// Material resistance (haptics issue, off for the kinematic `drill` command): the energy an
/// erosion step may spend. Erasing a node of volume V (mm^3) in a root of density rho (HU) costs
/// V * specificEnergy * max(rho, minDensityHu) / 1000 (J); unspent energy carries over. A step
/// spends at most energyJ and exactly the cost of what it erased (energyJ never goes negative).
struct ErosionBudget {
  double energyJ = 0.0;                 ///< energy delivered this step (in: added; out: left)
  double specificEnergyJPerMm3 = 0.05;  ///< J/mm^3 at 1000 HU
  double minDensityHu = 100.0;          ///< floor so that soft, low-HU tets still cost something
};

/// What one erosion step did.
struct StepResult {
  std::vector<std::uint32_t>
      changedRoots;  ///< root tets whose frontier or visibility changed, sorted
  /// Per changedRoots entry: the render cells of that root whose visible triangles may have
  /// changed (bit c: cell c, see kRenderCellDepth). Renderers re-extract only those cells.
  std::vector<std::uint64_t> changedCells;
  double removedVolumeMm3 = 0.0;
  std::uint64_t erasedNodes = 0;
  std::uint64_t refinedNodes = 0;
  /// Work, not result: nodes the walk classified or tested (roots and children). Incremental
  /// erosion lowers it; everything above is the same with and without it.
  std::uint64_t visitedNodes = 0;
  /// With a Protection: leaves at the deepest level that the step would have eroded but kept
  /// because they may lie within a structure's margin (0 without one).
  std::uint64_t protectedLeaves = 0;
  /// Material resistance (erode with an ErosionBudget): the energy did not reach all of the
  /// tool's capsule. The step then removed exactly what a plain erode(cutCapsule(tool, result))
  /// of the hierarchy as it was would remove: the material whose limit sub-tets' centroids lie
  /// within cutRadiusMm of the axis segment (candidates are erased nearest the axis first, and a
  /// coarse one that straddles the radius is refined or split first), and nothing else
  /// (tests/core/test_smooth_budget.cpp, without a Protection). Exception: when several
  /// candidates lie at the one distance where the energy runs out, those it pays for go (node
  /// order) and the others stay, exactly on the cut capsule's boundary.
  bool budgetLimited = false;
  /// When budgetLimited: midway between the farthest erased and the nearest kept candidate's
  /// centroid distance from the axis (mm, less than the tool's radius); when nothing was
  /// erased, half the nearest kept one's (0 when that lies on the axis: a capsule of radius 0
  /// cuts nothing).
  double cutRadiusMm = 0.0;
};

/// The region a step really cut: `tool`, with StepResult::cutRadiusMm as its radius when the
/// energy budget limited the step (the smooth cut surface and the shading follow this capsule).
inline Capsule cutCapsule(const Capsule& tool, const StepResult& r) {
  Capsule c = tool;
  if (r.budgetLimited && r.cutRadiusMm < c.radius) c.radius = r.cutRadiusMm;
  return c;
}

/// Visible surface: the exposed parts of the visible faces of the frontier, as triangles oriented
/// outward (counter-clockwise seen from outside the material). Points are merged exactly (a
/// sub-tet vertex shared by several roots is one point). mm.
struct SurfaceMesh {
  std::vector<double> points;  ///< x,y,z,...
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> rootId;  ///< per triangle: the root tet it belongs to
};

/// Render cells: the descendants of a root at this depth (8^2 = 64, one bit each in a 64-bit
/// mask). A visible triangle belongs to the cell holding its leaf; a leaf shallower than this
/// belongs to the first cell it covers (cell 0 for a root leaf, 8c for child c) and is visited
/// when any cell it covers is asked for. Steps mark every cell a shallow leaf covers, so
/// re-extracting the marked cells always replaces whole leaves.
inline constexpr int kRenderCellDepth = 2;
/// Every render cell of a root.
inline constexpr std::uint64_t kAllRenderCells = ~std::uint64_t{0};

/// One exposed visible triangle for renderers (forEachVisibleTriangle): corners in mm, oriented
/// outward, with their barycentric coordinates in the root tet (exact dyadic values) so that a
/// renderer can interpolate per-root-vertex data (normals of the original surface).
struct VisibleTriangle {
  std::array<Vec3, 3> corners{};
  std::array<std::array<double, 4>, 3> bary{};  ///< weights of the root's vertices 0..3
  std::uint32_t root = 0;
  int cell = 0;             ///< 0..63, see kRenderCellDepth
  bool onBoundary = false;  ///< lies on the mesh boundary (the original surface), not on a cut
};

/// Receives the triangles of forEachVisibleTriangle (a virtual call per triangle: no copies).
class VisibleTriangleSink {
 public:
  virtual ~VisibleTriangleSink() = default;
  virtual void add(const VisibleTriangle& triangle) = 0;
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

/// The erosion threads that the GUI, `tetdrill drill` and `tetdrill simulate` use unless told
/// (`auto`): 2 on a machine with at least 4 hardware threads, so that the haptic, render and GUI
/// threads keep a core each, else 1. The result of a step is the same for any count.
int autoErosionThreads(unsigned hardwareThreads);
/// autoErosionThreads of this machine (std::thread::hardware_concurrency).
int autoErosionThreads();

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
  /// Sets ErosionParams::threads (1..64; InputError otherwise). The result does not depend on it.
  void setThreads(int threads);

  /// Kinematic erosion (§3.2): refine nodes crossing the capsule down to dMax/aMin, Erase the
  /// leaves inside. A crossing leaf at the limit is erased iff its centroid is inside.
  StepResult erode(const Capsule& tool);
  /// Erosion with material resistance: as erode(), but erasing costs energy (see ErosionBudget);
  /// the nodes nearest the tool axis go first; budget->energyJ is left with what was not spent.
  /// When the energy does not last, the step cuts a thinner capsule (StepResult::budgetLimited,
  /// cutRadiusMm, cutCapsule). Deterministic: the same state, tool and energy give the same bytes
  /// (a .tdrec replay recomputes every step from its burr and energy).
  StepResult erode(const Capsule& tool, ErosionBudget& budget);

  /// Safe planning (`--protect`, protection.h): from now on erode() and fragments() remove only
  /// sub-tets proven outside every margin of `protection` (null: no protection, the default).
  /// Not part of save(): a loaded session starts unprotected.
  void setProtection(std::shared_ptr<const Protection> protection);
  [[nodiscard]] const Protection* protection() const;

  /// Carves a scalar field into the hierarchies (carve.h): every sub-tet where the field is below
  /// 0 is erased, as the drill erases; leaves at most params.maxDepth (capped at dMax) deep.
  /// Afterwards initialVolumeMm3() is the carved volume (save() stores it, load() restores it).
  CarveResult carve(const CarveField& field, const CarveParams& params);

  [[nodiscard]] double initialVolumeMm3() const;
  [[nodiscard]] double remainingVolumeMm3() const;
  [[nodiscard]] HierarchyStats stats() const;

  /// True when root r has at least one visible face (a border tet, for the spatial hash).
  [[nodiscard]] bool isBorderRoot(std::uint32_t root) const;
  /// Appends root r's exposed visible triangles to `out` (points not merged with other calls:
  /// each call appends its own points). For incremental rendering and collision.
  void appendVisibleTriangles(std::uint32_t root, SurfaceMesh& out) const;
  /// Visits root r's exposed visible triangles in the render cells of `cells` (see
  /// kRenderCellDepth), unmerged, with corner positions and barycentric coordinates. The
  /// triangles of all 64 cells are exactly those of appendVisibleTriangles(root).
  void forEachVisibleTriangle(std::uint32_t root, std::uint64_t cells,
                              VisibleTriangleSink& sink) const;
  /// The whole visible surface, points merged.
  [[nodiscard]] SurfaceMesh visibleSurface() const;
  /// The remaining sub-tets, points merged.
  [[nodiscard]] SubTetMesh remainingSubTets() const;
  /// The removed sub-tets (erased leaves: the cavity), points merged, same fields.
  [[nodiscard]] SubTetMesh removedSubTets() const;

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
