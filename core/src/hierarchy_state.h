// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: the state every part of the erosion engine shares (paper §2.1, "Data
// Structure"), and nothing else. The algorithms live one per file around it:
//   capsule_classify  §3.2 classification of a tet against the tool capsule
//   root_grid         the roots near the tool (a dense grid over the fixed roots)
//   neighbours        same-level neighbours across a face (from the parent, or the Tree Table)
//   visibility        the paper's Erase and Refine rules and their NTree visits
//   erosion           the frontier walk of one step; erosion_budget: the material-resistance mode
//   surface_walk      walks over the live leaves, visible triangles; point_merger: shared points
//   fragments         connected components of the remaining material
//   hierarchy_io      save/load of a session
//
// Layout:
//  - one pool of 32-bit node states for all hierarchies: pool[r] is root r, and the children of a
//    node are a block of 8 contiguous states pool[nRoots + 8b .. + 7];
//  - a node state is either "internal | block" or, for a leaf, 4 visible bits + an erased bit;
//  - node indices (root 0, children 8i+1..8i+8) are not stored: they follow from the path, and
//    every visit carries them (and the same-level neighbours, see NbRef) down from the root;
//  - the v_list (the paper's list of non-erased leaves) is implicit: the live leaves are found by
//    walking the instantiated part of each hierarchy, which costs no memory per node.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "erosion_threads.h"
#include "huge_page_allocator.h"
#include "root_grid.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/protection.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/tree_table.h"

namespace tetdrill::core::hierarchy {

using scheme::kMaxDepth;
using scheme::Lattice;

inline const scheme::Tables& kTab = scheme::tables();

// The node pool's and the planes' storage (huge_page_allocator.h).
using StateVector = std::vector<std::uint32_t, HugePageAllocator<std::uint32_t>>;

// ---- node state bits -------------------------------------------------------------------------
inline constexpr std::uint32_t kInternal = 1u << 31;
inline constexpr std::uint32_t kErased = 1u << 4;
inline constexpr std::uint32_t kVisMask = 0xFu;
inline constexpr std::uint32_t kBlockMask = 0x3FFFFFFFu;
// On an internal node: some leaf below may have a visible face (a conservative hint, never
// cleared while the node is internal), so surface walks skip the hidden parts of a hierarchy.
inline constexpr std::uint32_t kMayShow = 1u << 30;

inline bool isInternal(std::uint32_t s) { return (s & kInternal) != 0; }
// One masked compare each, no short-circuit: the walk reads them for 8 children at a time, and
// the branches that `!isInternal(s) && ...` compiled to were mispredicted.
inline bool isErased(std::uint32_t s) { return (s & (kInternal | kErased)) == kErased; }
inline bool isLiveLeaf(std::uint32_t s) { return (s & (kInternal | kErased)) == 0; }
// Only live leaves with a visible face, and the internal nodes that may hold them, can show.
inline bool mayShow(std::uint32_t s) {
  return isInternal(s) ? (s & kMayShow) != 0 : isLiveLeaf(s) && (s & kVisMask) != 0;
}

// Volume of a depth-d node in units of rootVolume / 8^kMaxDepth (red refinement halves edges, so
// all 8 children have exactly 1/8 of the parent's volume).
inline std::uint64_t unitsAt(int depth) { return std::uint64_t{1} << (3 * (kMaxDepth - depth)); }
inline constexpr double kUnitScale = 1.0 / static_cast<double>(std::uint64_t{1} << 60);

// The same-level node across a face (maybe not instantiated: then its deepest instantiated
// ancestor covers it). vmap: our vertex slot -> its vertex slot for the 3 shared vertices;
// vmap[ourFace] = face (its face on the shared triangle).
struct NbRef {
  std::uint32_t root = kNoTet;  // kNoTet: mesh boundary
  std::uint8_t face = 0;
  std::array<std::uint8_t, 4> vmap{};
  std::uint64_t index = 0;
};

// The render cells covered by the node with path `digits[0..depth)`: all of them for the root,
// the 8 below a depth-1 node, else the one holding it.
inline std::uint64_t cellsOfPath(const std::uint8_t* digits, int depth) {
  static_assert(kRenderCellDepth == 2, "one bit per depth-2 node in a 64-bit mask");
  if (depth <= 0) return kAllRenderCells;
  if (depth == 1) return std::uint64_t{0xFF} << (8 * digits[0]);
  return std::uint64_t{1} << (8 * digits[0] + digits[1]);
}
// The same for node index idx at `depth` (known by every caller: no depth walk per erasure).
inline std::uint64_t cellsOfIndex(std::uint64_t idx, int depth) {
  int d = depth;
  while (d > kRenderCellDepth) {
    idx = scheme::parentIndex(idx);
    --d;
  }
  std::uint8_t digits[2] = {0, 0};
  for (int k = d - 1; k >= 0; --k) {
    digits[k] = static_cast<std::uint8_t>(scheme::childNumber(idx));
    idx = scheme::parentIndex(idx);
  }
  return cellsOfPath(digits, d);
}

// The root meshes, the node pool with its allocation, the per-root volume counters and what the
// current step changed. Value type: copying gives an independent snapshot.
struct HierarchyState {
  TetMesh mesh;
  Adjacency adj;
  ErosionParams params;
  // Used by locate() only (neighbours.cpp; see doc/02-erosion.md, "Tree Table").
  std::shared_ptr<const TreeTable> treeTable;
  // pool[r] (r < nRoots) is root r; block b is pool[nRoots + 8b .. + 7].
  StateVector pool;
  std::vector<std::uint32_t> freeBlocks;
  std::vector<std::uint64_t> liveUnits;  // per root, in units of rootVolume / 8^kMaxDepth
  std::vector<double> rootVolume;
  double initialVolume = 0.0;
  // The largest |coordinate| of the mesh's points (init): it bounds every node's points too (a
  // rounded midpoint is never farther from 0 than its ends), so rounding margins can use it.
  double coordBound = 0.0;
  // Safe planning (protection.h): nodes it cannot prove outside every margin are not eroded.
  std::shared_ptr<const Protection> protection;
  RootGrid grid;  // an acceleration structure like the Tree Table: not counted in stats().bytes
  std::vector<std::uint32_t> near;  // scratch: the roots near this step's tool
  // ErosionParams::threads > 1: the pool and the plans of the parallel step (erosion_parallel.cpp).
  ErosionParallel parallel;

  // Per-step bookkeeping: the counters of the step in progress (null between steps) and the
  // roots and render cells it changed.
  StepResult* step = nullptr;
  std::vector<std::uint32_t> changed;          // roots changed this step, each once
  std::vector<std::uint8_t> changedFlag;       // per root: listed in `changed`
  std::vector<std::uint64_t> changedCellBits;  // per root: render cells changed this step

  // Incremental erosion (erosion_sweep.h): the capsule of the last plain step, while nothing
  // else has changed the hierarchies since (the budget step and fragment removal reset it).
  bool sweptValid = false;
  Capsule swept{};
  // The skip also needs every internal node to keep a live leaf, which the plain walk ensures
  // (it collapses erased blocks) but erasing by index does not: unknown until a scan says so.
  bool collapsedUnknown = true;
  std::uint32_t collapseScanWait = 0;  // plain steps until the next scan after a failed one
  // The state changed outside the plain walk.
  void forgetSweep() {
    sweptValid = false;
    collapsedUnknown = true;
    collapseScanWait = 0;
    planesStale = true;
  }

  // The plane skip (doc/02-erosion.md, "Cached separating planes"; erosion_walk.h): per block b,
  // for the internal node whose children are block b, a half-space {x : x . w >= s} holding all
  // of that node that a plain step could change (packed direction and level; kNoPlane: none).
  // Meaningful only while !planesStale; a new or reused block has none.
  static constexpr std::uint32_t kNoPlane = 0;
  StateVector planes;
  bool planesStale = true;
  double planeRange = 1.0;      // 1 + (a bit more than) the largest |point| of the mesh
  double planeStepLimit = 0.0;  // the longest step (axis length, mm) that uses the planes
  // Serial steps' visits that every child's plane settled (erosion_walk.h; tests only).
  std::uint64_t planeSettledVisits = 0;

  // Builds adjacency, root states (boundary faces visible), volumes and the root grid.
  void init();

  [[nodiscard]] std::uint32_t nRoots() const {
    return static_cast<std::uint32_t>(mesh.tets.size());
  }
  [[nodiscard]] std::uint64_t blockBase(std::uint32_t state) const {
    return nRoots() + 8 * std::uint64_t{state & kBlockMask};
  }
  [[nodiscard]] std::array<Vec3, 4> rootPoints(std::uint32_t r) const {
    const auto& t = mesh.tets[r];
    return {mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]), mesh.point(t[3])};
  }

  // A free block of 8 states (reused from the free list, else appended). Throws ProcessingError
  // past 2^30 blocks.
  std::uint64_t allocBlock() {
    if (!freeBlocks.empty()) {
      const std::uint32_t b = freeBlocks.back();
      freeBlocks.pop_back();
      if (b < planes.size()) planes[b] = kNoPlane;
      return b;
    }
    const std::uint64_t b = (pool.size() - nRoots()) / 8;
    if (b > kBlockMask) throw ProcessingError("erosion: more than 2^30 node blocks");
    // Grow by 1/8 rather than doubling: bytes per node stays close to 4 (amortised O(1) still).
    if (pool.size() + 8 > pool.capacity()) pool.reserve(pool.capacity() + pool.capacity() / 8 + 64);
    pool.resize(pool.size() + 8, 0);
    if (planes.size() == b) {
      if (planes.size() + 1 > planes.capacity()) {
        planes.reserve(planes.capacity() + planes.capacity() / 8 + 8);
      }
      planes.push_back(kNoPlane);
    }
    return b;
  }

  // Erased volume accounting of one node of `depth` in root r.
  void countErased(std::uint32_t r, int depth) {
    liveUnits[r] -= unitsAt(depth);
    if (step) {
      step->removedVolumeMm3 += rootVolume[r] * static_cast<double>(unitsAt(depth)) * kUnitScale;
      ++step->erasedNodes;
    }
  }

  // Lists a changed root once: erasing a cavity pushes the same few roots thousands of times,
  // and sorting those duplicates cost more than the flags.
  void markChanged(std::uint32_t r) {
    if (changedFlag.size() != nRoots()) changedFlag.assign(nRoots(), 0);
    if (changedFlag[r]) return;
    changedFlag[r] = 1;
    changed.push_back(r);
  }
  // Marks root r changed in the render cells of `cells` (kRenderCellDepth). Called once or more
  // per erased node (6M calls on the box's 2 s stroke): once both lists are sized, the flag and
  // the bits only, inline (the general path was ~45 instructions behind a call).
  void markCells(std::uint32_t r, std::uint64_t cells) {
    const std::size_t n = nRoots();
    if (changedFlag.size() != n || changedCellBits.size() != n) [[unlikely]] {
      markCellsSizing(r, cells);
      return;
    }
    if (!changedFlag[r]) {
      changedFlag[r] = 1;
      changed.push_back(r);
    }
    changedCellBits[r] |= cells;
  }
  // markCells while a list is not sized yet (hierarchy_state.cpp).
  void markCellsSizing(std::uint32_t r, std::uint64_t cells);
  void clearChanged() {
    for (const std::uint32_t r : changed) {
      changedFlag[r] = 0;
      if (!changedCellBits.empty()) changedCellBits[r] = 0;
    }
    changed.clear();
  }
  // Moves the changed roots (sorted) and their cells into res; the lists are left empty.
  void takeChanged(StepResult& res) {
    std::sort(changed.begin(), changed.end());
    res.changedRoots = changed;
    res.changedCells.resize(changed.size());
    for (std::size_t i = 0; i < changed.size(); ++i) {
      res.changedCells[i] = changedCellBits.empty() ? kAllRenderCells : changedCellBits[changed[i]];
    }
    clearChanged();
  }

  // Live volume below a slot, in units.
  [[nodiscard]] std::uint64_t liveUnitsBelow(std::uint64_t slot, int depth) const;
  // Whether a live leaf below slot has a visible face (isBorderRoot).
  [[nodiscard]] bool hasVisible(std::uint64_t slot) const;
  // Whether an internal node has only erased leaves below it (not collapsed).
  [[nodiscard]] bool hasUncollapsedErased() const;
  [[nodiscard]] double remaining() const;
  [[nodiscard]] HierarchyStats stats() const;

 private:
  void countLeaves(std::uint64_t slot, HierarchyStats& st) const;
};

}  // namespace tetdrill::core::hierarchy

namespace tetdrill::core {
// The public class's private implementation is the shared state itself.
struct HierarchicalMesh::Impl : hierarchy::HierarchyState {};
}  // namespace tetdrill::core
