// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: walks over the frontier for output (the paper's v_list, implicit here: the
// live leaves are found by walking the instantiated part of a hierarchy) and the visible surface
// built from it.
#pragma once
#include <array>
#include <cstdint>

#include "hierarchy_state.h"
#include "neighbours.h"
#include "point_merger.h"

namespace tetdrill::core::hierarchy {

// A node met by a walk, with everything its path determines.
struct LeafVisit {
  std::uint32_t root;
  std::uint64_t slot;
  std::uint64_t index;
  int depth;
  int sign;                    // orientation of the node relative to its root (+1/-1)
  std::array<Lattice, 4> lat;  // its vertices in the root (exact barycentric weights)
  std::array<NbRef, 4> refs;   // same-level neighbours (only when the walk asks for them)
};

inline LeafVisit childVisit(const LeafVisit& v, std::uint64_t base, int c, bool withRefs) {
  LeafVisit cv;
  cv.root = v.root;
  cv.slot = base + c;
  cv.index = scheme::childIndex(v.index, c);
  cv.depth = v.depth + 1;
  cv.sign = v.sign * kTab.childSign[c];
  cv.lat = scheme::childLattice(v.lat, c);
  if (withRefs) {
    for (int k = 0; k < 4; ++k) cv.refs[k] = childRef(v.refs, v.root, v.index, c, k);
  }
  return cv;
}

// Calls fn(visit) for each live leaf below v. onlyShowing: skip subtrees without visible faces
// (the kMayShow hint).
template <class Fn>
void walkLiveLeaves(const HierarchyState& h, const LeafVisit& v, bool withRefs, Fn& fn,
                    bool onlyShowing) {
  const std::uint32_t s = h.pool[v.slot];
  if (!isInternal(s)) {
    if (!(s & kErased)) fn(v);
    return;
  }
  if (onlyShowing && !(s & kMayShow)) return;
  const std::uint64_t base = h.blockBase(s);
  for (int c = 0; c < 8; ++c) {
    if (onlyShowing && !mayShow(h.pool[base + c])) continue;
    walkLiveLeaves(h, childVisit(v, base, c, withRefs), withRefs, fn, onlyShowing);
  }
}

// The v_list of root r: fn(visit) for each of its live leaves.
template <class Fn>
void forEachLiveLeaf(const HierarchyState& h, std::uint32_t r, bool withRefs, Fn&& fn,
                     bool onlyShowing = false) {
  LeafVisit v{r, r, 0, 0, 1, scheme::rootLattice(), {}};
  if (withRefs) v.refs = rootRefs(h, r);
  walkLiveLeaves(h, v, withRefs, fn, onlyShowing);
}

// Appends the exposed parts of root r's visible faces to out (points merged by merger).
void appendVisible(const HierarchyState& h, std::uint32_t r, SurfaceMesh& out, PointMerger& merger);

// The visible triangles of root r in the render cells `cells`, unmerged, to sink.
void visibleInCells(const HierarchyState& h, std::uint32_t r, std::uint64_t cells,
                    VisibleTriangleSink& sink);

}  // namespace tetdrill::core::hierarchy
