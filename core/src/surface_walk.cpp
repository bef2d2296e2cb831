// SPDX-License-Identifier: AGPL-3.0-or-later
// The visible surface (surface_walk.h): the exposed parts of the visible faces of live leaves.
#include "surface_walk.h"

#include <utility>

namespace tetdrill::core::hierarchy {

namespace {

Lattice latticeMid(const Lattice& a, const Lattice& b) {
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2, (a[3] + b[3]) / 2};
}

// walkLiveLeaves(h, childVisit(v, base, c, true), true, fn, true) for a child that may show,
// except that a leaf gets the neighbour refs of its visible faces only: emitVisible reads no
// other (the leaves are most of the visits, and most show one face).
template <class Fn>
void walkShowingChild(const HierarchyState& h, const LeafVisit& v, std::uint64_t base, int c,
                      Fn& fn) {
  const std::uint32_t s = h.pool[base + c];
  LeafVisit cv = childVisit(v, base, c, false);
  if (!isInternal(s)) {
    if (s & kErased) return;
    for (int f = 0; f < 4; ++f) {
      if (s & (1u << f)) childRefInto(cv.refs[f], v.refs, v.root, v.index, c, f);
    }
    fn(cv);
    return;
  }
  if (!(s & kMayShow)) return;
  for (int f = 0; f < 4; ++f) childRefInto(cv.refs[f], v.refs, v.root, v.index, c, f);
  const std::uint64_t b = h.blockBase(s);
  for (int k = 0; k < 8; ++k) {
    if (mayShow(h.pool[b + k])) walkShowingChild(h, cv, b, k, fn);
  }
}

// The live leaves that may show, of the render cells in `cells` (kRenderCellDepth), with
// their cell: the walk of appendVisible restricted to those cells.
template <class Fn>
void forEachShowingLeafInCells(const HierarchyState& h, std::uint32_t r, std::uint64_t cells,
                               Fn&& fn) {
  if (cells == 0) return;
  LeafVisit v0{r, r, 0, 0, 1, scheme::rootLattice(), rootRefs(h, r)};
  const std::uint32_t s = h.pool[r];
  if (!isInternal(s)) {
    if (!(s & kErased)) fn(v0, 0);
    return;
  }
  if (!(s & kMayShow)) return;
  const std::uint64_t base = h.blockBase(s);
  for (int c1 = 0; c1 < 8; ++c1) {
    const std::uint64_t byte = (cells >> (8 * c1)) & 0xFFu;
    if (byte == 0 || !mayShow(h.pool[base + c1])) continue;
    const LeafVisit v1 = childVisit(v0, base, c1, true);
    const std::uint32_t s1 = h.pool[v1.slot];
    if (!isInternal(s1)) {
      fn(v1, 8 * c1);  // a depth-1 leaf belongs to the first cell it covers
      continue;
    }
    const std::uint64_t base1 = h.blockBase(s1);
    for (int c2 = 0; c2 < 8; ++c2) {
      if (!((byte >> c2) & 1u) || !mayShow(h.pool[base1 + c2])) continue;
      const int cell = 8 * c1 + c2;
      auto inCell = [&](const LeafVisit& leaf) { fn(leaf, cell); };
      walkShowingChild(h, v1, base1, c2, inCell);
    }
  }
}

// Emits our face triangle `tri` (positions != f) oriented outward.
template <class Emit>
void emitTri(int f, int sign, const std::array<Lattice, 4>& tri, Emit& emit,
             bool onBoundary = false) {
  int k[3];
  int n = 0;
  for (int j = 0; j < 4; ++j) {
    if (j != f) k[n++] = j;
  }
  // For a positively oriented tet, faces 0 and 2 are outward in slot order, 1 and 3 reversed.
  const bool reverse = ((f & 1) != 0) != (sign < 0);
  if (reverse) std::swap(k[1], k[2]);
  emit(tri[k[0]], tri[k[1]], tri[k[2]], onBoundary);
}

// Exact surface (design note): recurse the face's quadtree along the other side's hierarchy and
// emit the sub-triangles where the other side is erased.
template <class Emit>
void emitExposed(const HierarchyState& h, std::uint64_t theirSlot,
                 const std::array<std::uint8_t, 4>& vmap, int f, int sign,
                 const std::array<Lattice, 4>& tri, Emit& emit) {
  const std::uint32_t s = h.pool[theirSlot];
  if (!isInternal(s)) {
    if (s & kErased) emitTri(f, sign, tri, emit);
    return;
  }
  const std::uint64_t base = h.blockBase(s);
  for (int q = 0; q < 5; ++q) {
    if (q == f) continue;
    const auto pairs = scheme::subTrianglePairs(f, q);
    const scheme::CrossLink link = scheme::crossChild(vmap, f, pairs, f);
    std::array<Lattice, 4> sub{};
    for (int k = 0; k < 4; ++k) {
      if (k != f) sub[k] = latticeMid(tri[pairs[k].a], tri[pairs[k].b]);
    }
    emitExposed(h, base + link.child, link.vmap, f, sign, sub, emit);
  }
}

template <class Emit>
void emitVisible(const HierarchyState& h, const LeafVisit& v, Emit& emit) {
  const std::uint32_t s = h.pool[v.slot];
  for (int f = 0; f < 4; ++f) {
    if (!(s & (1u << f))) continue;
    const NbRef& ref = v.refs[f];
    if (ref.root == kNoTet) {
      emitTri(f, v.sign, v.lat, emit, true);
      continue;
    }
    int reached = 0, depth = 0;
    const std::uint64_t slot = resolveSlot(h, ref, reached, depth);
    if (reached < depth) {
      if (h.pool[slot] & kErased) emitTri(f, v.sign, v.lat, emit);
      continue;
    }
    emitExposed(h, slot, ref.vmap, f, v.sign, v.lat, emit);
  }
}

}  // namespace

void appendVisible(const HierarchyState& h, std::uint32_t r, SurfaceMesh& out,
                   PointMerger& merger) {
  const auto& tet = h.mesh.tets[r];
  auto emit = [&](const Lattice& a, const Lattice& b, const Lattice& c, bool) {
    out.triangles.push_back({merger.get(tet, a), merger.get(tet, b), merger.get(tet, c)});
    out.rootId.push_back(r);
  };
  forEachLiveLeaf(
      h, r, true, [&](const LeafVisit& v) { emitVisible(h, v, emit); }, true);
}

void visibleInCells(const HierarchyState& h, std::uint32_t r, std::uint64_t cells,
                    VisibleTriangleSink& sink) {
  const std::array<Vec3, 4> p = h.rootPoints(r);
  VisibleTriangle vt;
  vt.root = r;
  auto emit = [&](const Lattice& a, const Lattice& b, const Lattice& c, bool onBoundary) {
    const Lattice* l[3] = {&a, &b, &c};
    for (int k = 0; k < 3; ++k) {
      Vec3 x{0.0, 0.0, 0.0};
      for (int j = 0; j < 4; ++j) {
        const double w = static_cast<double>((*l[k])[j]) / static_cast<double>(scheme::kLatticeOne);
        vt.bary[k][j] = w;
        for (int d = 0; d < 3; ++d) x[d] += w * p[j][d];
      }
      vt.corners[k] = x;
    }
    vt.onBoundary = onBoundary;
    sink.add(vt);
  };
  forEachShowingLeafInCells(h, r, cells, [&](const LeafVisit& v, int cell) {
    vt.cell = cell;
    emitVisible(h, v, emit);
  });
}

}  // namespace tetdrill::core::hierarchy
