// SPDX-License-Identifier: AGPL-3.0-or-later
// Refine and Erase with the paper's visibility rules (visibility.h, §2.1).
#include "visibility.h"

#include <algorithm>
#include <bit>

#include "neighbours.h"

namespace tetdrill::core::hierarchy {

namespace {

// The subtree part of an NTree: the live leaves below `slot` on its face `face`. kAny: true
// when some live leaf touches the face; otherwise, true when live leaves cover all of it.
template <bool kAny>
bool ntreeLive(const HierarchyState& h, std::uint64_t slot, int face) {
  const std::uint32_t s = h.pool[slot];
  if (!isInternal(s)) return (s & kErased) == 0;
  const std::uint64_t base = h.blockBase(s);
  const auto& cof = kTab.childOnFace[face];
  for (int q = 0; q < 5; ++q) {
    if (q == face) continue;
    if (ntreeLive<kAny>(h, base + cof[q].child, cof[q].face) == kAny) return kAny;
  }
  return !kAny;
}

// Sets the visible bit of the live leaves of the NTree below (slot, face); returns whether a
// bit was new. `live` becomes true when the region has a live leaf at all.
bool ntreeSetVisible(HierarchyState& h, std::uint64_t slot, int face, bool& live) {
  const std::uint32_t s = h.pool[slot];
  if (!isInternal(s)) {
    if (s & kErased) return false;
    live = true;
    if (s & (1u << face)) return false;
    h.pool[slot] = s | (1u << face);
    return true;
  }
  const std::uint64_t base = h.blockBase(s);
  const auto& cof = kTab.childOnFace[face];
  bool any = false;
  for (int q = 0; q < 5; ++q) {
    if (q == face) continue;
    any = ntreeSetVisible(h, base + cof[q].child, cof[q].face, live) || any;
  }
  if (any) h.pool[slot] |= kMayShow;
  return any;
}

// The first node index of each depth, (8^d - 1) / 7 (indexOffset without the division).
constexpr std::array<std::uint64_t, kMaxDepth + 1> kFirstIndex = [] {
  std::array<std::uint64_t, kMaxDepth + 1> t{};
  for (int d = 1; d <= kMaxDepth; ++d) t[static_cast<std::size_t>(d)] = 8 * t[d - 1] + 1;
  return t;
}();

// onParentFaces()[c][m]: the faces of child c that lie on a parent face in the mask m.
using OnParentFaces = std::array<std::array<std::uint32_t, 16>, 8>;
const OnParentFaces& onParentFaces() {
  static const OnParentFaces table = [] {
    OnParentFaces t{};
    for (int c = 0; c < 8; ++c) {
      for (std::uint32_t m = 0; m < 16; ++m) {
        for (int f = 0; f < 4; ++f) {
          const int g = kTab.childFace[c][f].parentFace;
          if (g >= 0 && (m & (1u << g))) t[static_cast<std::size_t>(c)][m] |= 1u << f;
        }
      }
    }
    return t;
  }();
  return table;
}

// The node whose Erase rule runs: node `index` of root `root`, at `depth`, in `slot`.
struct ErasedNode {
  std::uint32_t root;
  std::uint64_t slot;
  std::uint64_t index;
  int depth;
  bool ancestorsMayShow = false;  // kMayShow already set on its ancestors
};

// The visible bit of face `face` of the live leaf in `slot` (state s) is set: any when it is new,
// grew when it was set already and the face is newly exposed.
inline void showLeafFace(HierarchyState& h, std::uint64_t slot, std::uint32_t s, int face,
                         bool exposes, bool& any, bool& grew) {
  if (!(s & (1u << face))) {
    h.pool[slot] = s | (1u << face);
    any = true;
  } else {
    grew = exposes;
  }
}

// ntreeSetVisible's visit of the same-level neighbour in `slot` (a leaf without the call).
inline void showNeighbour(HierarchyState& h, std::uint64_t slot, int face, bool exposes, bool& any,
                          bool& grew) {
  const std::uint32_t s = h.pool[slot];
  if (!isInternal(s)) {
    if (!(s & kErased)) showLeafFace(h, slot, s, face, exposes, any, grew);
    return;
  }
  bool live = false;
  any = ntreeSetVisible(h, slot, face, live);
  grew = !any && exposes && live;
}

// The Erase rule past the walk to the neighbour across `ref` (node (depth, offset), walked to
// `slot` at depth `reached`): the neighbour's NTree, or the face of the coarser leaf reached that
// holds ours, becomes visible, and the render cells of what changed are marked.
inline void showAcross(HierarchyState& h, std::uint32_t nbRoot, int nbFace, std::uint64_t slot,
                       int reached, int depth, std::uint64_t offset, bool exposes, bool& any,
                       bool& grew) {
  if (reached < depth) {
    // A coarser leaf covers the neighbour: find its face that contains ours.
    int face = nbFace;
    for (int k = depth - 1; k >= reached; --k) {
      face = kTab.childFace[pathDigit(offset, depth, k)][face].parentFace;
    }
    const std::uint32_t s = h.pool[slot];
    if (face >= 0 && isLiveLeaf(s)) showLeafFace(h, slot, s, face, exposes, any, grew);
  } else {
    showNeighbour(h, slot, nbFace, exposes, any, grew);
  }
  if (any || grew) h.markCells(nbRoot, cellsOfOffset(offset, depth, std::min(reached, depth)));
}

// The Erase rule across a face inside e's parent, to the sibling `sibling` on its face `face`:
// in e's block, no walk. Its render cells are e's, which the caller marked, below
// kRenderCellDepth; its ancestors are e's.
inline void siblingRule(HierarchyState& h, ErasedNode& e, int sibling, int face, bool exposes) {
  bool any = false;
  bool grew = false;
  const std::uint64_t slot = e.slot - static_cast<std::uint64_t>(scheme::childNumber(e.index)) +
                             static_cast<std::uint64_t>(sibling);
  showNeighbour(h, slot, face, exposes, any, grew);
  if ((any || grew) && e.depth <= kRenderCellDepth) {
    h.markCells(e.root,
                cellsOfIndex(scheme::childIndex(scheme::parentIndex(e.index), sibling), e.depth));
  }
  if (any && !e.ancestorsMayShow) {
    e.ancestorsMayShow = true;
    const int depth = e.depth;
    const std::uint64_t offset = indexOffset(e.index, depth);
    std::uint64_t p = e.root;
    for (int k = 0; k < depth; ++k) {
      h.pool[p] |= kMayShow;
      p = h.blockBase(h.pool[p]) + static_cast<std::uint64_t>(pathDigit(offset, depth, k));
    }
  }
}

// The Erase rule to the same-level neighbour (root nbRoot, its face nbFace, node (depth, offset))
// whose path from its root is slots[0..reached] (walkPathFrom<true>).
inline void acrossRule(HierarchyState& h, std::uint32_t nbRoot, int nbFace, int depth,
                       std::uint64_t offset, const std::uint64_t* slots, int reached,
                       bool exposes) {
  bool any = false;
  bool grew = false;
  const std::uint64_t slot = slots[static_cast<std::size_t>(reached)];
  // A leaf that shows a face already has kMayShow on its ancestors (see eraseLeafBody).
  const bool pathMarked = isLiveLeaf(h.pool[slot]) && (h.pool[slot] & kVisMask) != 0;
  showAcross(h, nbRoot, nbFace, slot, reached, depth, offset, exposes, any, grew);
  if (any && !pathMarked) {
    for (int k = 0; k < reached; ++k) h.pool[slots[k]] |= kMayShow;
  }
}

// Erase rule (§2.1) for one face of an erased node e: the leaves of NTree(adj(t,i), j) become
// visible. `exposes`: material on our side of the face was live until now, so the neighbour's
// exposed part grows even where its visible bits were already set (a face partly exposed
// before): its render cells change.
void eraseRule(HierarchyState& h, ErasedNode& e, const NbRef& ref, bool exposes) {
  if (ref.root == kNoTet) return;
  if (ref.root == e.root && e.depth > 0 &&
      scheme::parentIndex(ref.index) == scheme::parentIndex(e.index)) {
    siblingRule(h, e, scheme::childNumber(ref.index), ref.face, exposes);
    return;
  }
  // The path to a same-level neighbour: its depth is e's (none taken from the index), and the
  // walk stops at d_max at the latest.
  std::array<std::uint64_t, kMaxDepth + 1> slots;  // NOLINT: written up to `reached`
  const int depth = e.depth;
  const std::uint64_t offset = ref.index - kFirstIndex[static_cast<std::size_t>(depth)];
  const int reached = walkPathFrom<true>(h, ref.root, depth, offset, slots.data());
  acrossRule(h, ref.root, ref.face, depth, offset, slots.data(), reached, exposes);
}

// The Erase rule's neighbour walk as it was before session 13 (resolvePath: the depth from the
// index): eraseRule with it is the tests' reference (eraseLeafFacesReference).
void eraseRuleReference(HierarchyState& h, ErasedNode& e, const NbRef& ref) {
  if (ref.root == kNoTet) return;
  if (ref.root == e.root && e.depth > 0 &&
      scheme::parentIndex(ref.index) == scheme::parentIndex(e.index)) {
    eraseRule(h, e, ref, true);  // the sibling's case has no walk
    return;
  }
  bool any = false;
  bool grew = false;
  std::array<std::uint64_t, kMaxDepth + 1> slots;  // NOLINT: written up to `reached`
  int depth = 0;
  std::uint64_t offset = 0;
  const int reached = resolvePath(h, ref, depth, offset, slots.data());
  const std::uint64_t slot = slots[static_cast<std::size_t>(reached)];
  showAcross(h, ref.root, ref.face, slot, reached, depth, offset, true, any, grew);
  if (any) {
    for (int k = 0; k < reached; ++k) h.pool[slots[static_cast<std::size_t>(k)]] |= kMayShow;
  }
}

// eraseLeafFaces, inlined into eraseLeaf (the walk's call per erased leaf).
// The erasure of live leaf `slot` before its Erase rule runs (eraseLeafBody, eraseLimitChild):
// the leaf is marked erased, its volume and render cells counted; returns the node for the rule.
inline ErasedNode markLeafErased(HierarchyState& h, std::uint32_t r, std::uint64_t slot,
                                 std::uint64_t idx, int depth) {
  const bool shown = (h.pool[slot] & kVisMask) != 0;
  h.pool[slot] = kErased;
  h.countErased(r, depth);
  h.markCells(r, cellsOfIndex(idx, depth));
  ErasedNode e{r, slot, idx, depth};
  // A live leaf with a visible face has kMayShow on all its ancestors (the surface walks skip
  // the internal nodes without it): a sibling's rule need not walk them again.
  e.ancestorsMayShow = shown;
  return e;
}

inline void eraseLeafBody(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                          int depth, const std::array<NbRef, 4>& refs, std::uint32_t faces) {
  ErasedNode e = markLeafErased(h, r, slot, idx, depth);
  for (int f = 0; f < 4; ++f) {
    if (faces & (1u << f)) eraseRule(h, e, refs[f], true);
  }
}

// Erases every live leaf below slot, frees the blocks; slot becomes an erased leaf.
void eraseBelow(HierarchyState& h, std::uint32_t r, std::uint64_t slot, int depth) {
  const std::uint32_t s = h.pool[slot];
  if (!isInternal(s)) {
    if (!(s & kErased)) h.countErased(r, depth);
    h.pool[slot] = kErased;
    return;
  }
  const std::uint64_t base = h.blockBase(s);
  for (int c = 0; c < 8; ++c) eraseBelow(h, r, base + c, depth + 1);
  h.freeBlocks.push_back(s & kBlockMask);
  h.pool[slot] = kErased;
}

// What refine() meets across the node's visible faces: the faces whose same-level neighbour is
// internal (with its children's base) and those whose neighbour, or the coarser leaf reached
// first, is live. The path to each neighbour is walked once.
struct AcrossVisible {
  std::array<std::uint64_t, 4> nbBase{};
  std::uint32_t internal = 0, live = 0;
};
[[gnu::always_inline]] inline AcrossVisible acrossVisibleFaces(const HierarchyState& h,
                                                               std::uint32_t vis,
                                                               const std::array<NbRef, 4>& refs) {
  AcrossVisible out;
  std::array<std::uint64_t, kMaxDepth + 1> slots;  // NOLINT: written up to `reached`
  for (int g = 0; g < 4; ++g) {
    if (!(vis & (1u << g)) || refs[g].root == kNoTet) continue;
    int depth = 0;
    std::uint64_t offset = 0;
    const int reached = resolvePath(h, refs[g], depth, offset, slots.data());
    const std::uint32_t s = h.pool[slots[reached]];
    if (reached == depth && isInternal(s)) {
      out.internal |= 1u << g;
      out.nbBase[g] = h.blockBase(s);
    } else if (!(s & kErased)) {
      out.live |= 1u << g;
    }
  }
  return out;
}

}  // namespace

void refine(HierarchyState& h, std::uint32_t /*r*/, std::uint64_t slot, std::uint64_t /*idx*/,
            const std::array<NbRef, 4>& refs) {
  const std::uint32_t vis = h.pool[slot] & kVisMask;
  // Refine rule (§2.1): a child face inside the node or on a hidden face of it is hidden; one on
  // a visible face g is visible iff the NTree visit on the other side meets an erased leaf (or g
  // is on the mesh boundary). That neighbour is a child of the node's neighbour across g, so the
  // path to the latter is walked once per face: when it is internal, each child's visit is the
  // subtree below one of its children; else the leaf reached covers all four children's regions
  // (covered iff it is live).
  const AcrossVisible across = acrossVisibleFaces(h, vis, refs);
  const std::array<std::uint64_t, 4>& nbBase = across.nbBase;
  const std::uint32_t nbInternal = across.internal, nbLive = across.live;
  const std::uint64_t b = h.allocBlock();
  const std::uint64_t base = h.nRoots() + 8 * b;
  std::uint32_t mayShowBit = 0;
  // Across the visible faces with no internal neighbour a child face is visible iff the
  // neighbour is not live: those faces' bits come from a table; only the faces on a parent face
  // with an internal neighbour are visited one by one.
  const OnParentFaces& onParent = onParentFaces();
  const std::uint32_t open = vis & ~nbLive & ~nbInternal;
  const std::uint32_t visit = vis & nbInternal;
  for (int c = 0; c < 8; ++c) {
    std::uint32_t bits = onParent[static_cast<std::size_t>(c)][open];
    for (std::uint32_t todo = onParent[static_cast<std::size_t>(c)][visit]; todo;
         todo &= todo - 1) {
      const int f = std::countr_zero(todo);
      const int g = kTab.childFace[c][f].parentFace;
      const scheme::CrossLink& link = crossLink(scheme::vmapCode(refs[g].vmap), c, f);
      if (!ntreeLive<false>(h, nbBase[g] + link.child, link.vmap[f])) bits |= 1u << f;
    }
    h.pool[base + c] = bits;
    if (bits) mayShowBit = kMayShow;
  }
  h.pool[slot] = kInternal | mayShowBit | static_cast<std::uint32_t>(b);
  if (h.step) ++h.step->refinedNodes;
}

void refineReference(HierarchyState& h, std::uint32_t /*r*/, std::uint64_t slot,
                     std::uint64_t /*idx*/, const std::array<NbRef, 4>& refs) {
  const std::uint32_t vis = h.pool[slot] & kVisMask;
  // The Refine rule as refine() was before session 13 (every child face looked up).
  const AcrossVisible across = acrossVisibleFaces(h, vis, refs);
  const std::array<std::uint64_t, 4>& nbBase = across.nbBase;
  const std::uint32_t nbInternal = across.internal, nbLive = across.live;
  const std::uint64_t b = h.allocBlock();
  const std::uint64_t base = h.nRoots() + 8 * b;
  std::uint32_t mayShowBit = 0;
  for (int c = 0; c < 8; ++c) {
    std::uint32_t bits = 0;
    for (int f = 0; f < 4; ++f) {
      const int g = kTab.childFace[c][f].parentFace;
      if (g < 0 || !(vis & (1u << g))) continue;
      bool covered = false;
      if (nbInternal & (1u << g)) {
        const scheme::CrossLink& link = crossLink(scheme::vmapCode(refs[g].vmap), c, f);
        covered = ntreeLive<false>(h, nbBase[g] + link.child, link.vmap[f]);
      } else {
        covered = (nbLive & (1u << g)) != 0;
      }
      if (!covered) bits |= 1u << f;
    }
    h.pool[base + c] = bits;
    if (bits) mayShowBit = kMayShow;
  }
  h.pool[slot] = kInternal | mayShowBit | static_cast<std::uint32_t>(b);
  if (h.step) ++h.step->refinedNodes;
}

std::uint32_t eraseRuleFaces(std::uint32_t state, int depth, int dMax) {
  // A visible face of a leaf at d_max: a single leaf covers the region across it (a same-level
  // node at d_max has no children, else a coarser leaf covers it), and the face is visible
  // because that leaf is erased (exact visible bits, §2.1), or it is on the mesh boundary.
  return depth >= dMax ? ~state & kVisMask : kVisMask;
}

void eraseLeaf(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
               const std::array<NbRef, 4>& refs) {
  eraseLeafBody(h, r, slot, idx, depth, refs, eraseRuleFaces(h.pool[slot], depth, h.params.dMax));
}

void eraseLeafFaces(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                    int depth, const std::array<NbRef, 4>& refs, std::uint32_t faces) {
  eraseLeafBody(h, r, slot, idx, depth, refs, faces);
}

void eraseLeafFacesReference(HierarchyState& h, std::uint32_t r, std::uint64_t slot,
                             std::uint64_t idx, int depth, const std::array<NbRef, 4>& refs,
                             std::uint32_t faces) {
  h.pool[slot] = kErased;
  h.countErased(r, depth);
  h.markCells(r, cellsOfIndex(idx, depth));
  ErasedNode e{r, slot, idx, depth};
  for (int f = 0; f < 4; ++f) {
    if (faces & (1u << f)) eraseRuleReference(h, e, refs[f]);
  }
}

void eraseLimitChild(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                     int depth, const std::array<NbRef, 4>& parentRefs, int c,
                     ParentNeighbourPaths& paths) {
  // eraseLeafBody with eraseRuleFaces at d_max, in the same order, each face's neighbour taken
  // from the parent's as childRefInto takes it, but only its root, face and index, and only for
  // the faces the rule visits.
  const std::uint32_t faces = ~h.pool[slot] & kVisMask;
  ErasedNode e = markLeafErased(h, r, slot, idx, depth);
  for (std::uint32_t m = faces; m != 0; m &= m - 1) {
    const int f = std::countr_zero(m);
    const scheme::ChildFace& cf = kTab.childFace[c][f];
    if (cf.parentFace < 0) {
      siblingRule(h, e, cf.sibling, cf.siblingMap[static_cast<std::size_t>(f)], true);
      continue;
    }
    const int g = cf.parentFace;
    const NbRef& p = parentRefs[static_cast<std::size_t>(g)];
    if (p.root == kNoTet) continue;
    const scheme::CrossLink& link = crossLink(scheme::vmapCode(p.vmap), c, f);
    // The neighbour is child link.child of p: the path to p, walked once per parent face,
    // and one step more.
    const std::uint64_t pOffset = p.index - kFirstIndex[static_cast<std::size_t>(depth - 1)];
    std::uint64_t* slots = paths.slots[static_cast<std::size_t>(g)].data();
    int& pReached = paths.reached[static_cast<std::size_t>(g)];
    if (pReached < 0) pReached = walkPathFrom<true>(h, p.root, depth - 1, pOffset, slots);
    int reached = pReached;
    if (reached == depth - 1) {
      const std::uint32_t ps = h.pool[slots[reached]];
      if (isInternal(ps)) {
        slots[depth] = h.blockBase(ps) + link.child;
        reached = depth;
      }
    }
    acrossRule(h, p.root, link.vmap[static_cast<std::size_t>(f)], depth, pOffset * 8 + link.child,
               slots, reached, true);
  }
}

void eraseSubtree(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                  int depth, const std::array<NbRef, 4>& refs) {
  bool exposes[4];
  for (int f = 0; f < 4; ++f) exposes[f] = ntreeLive<true>(h, slot, f);
  eraseBelow(h, r, slot, depth);
  h.markCells(r, cellsOfIndex(idx, depth));
  ErasedNode e{r, slot, idx, depth};
  for (int f = 0; f < 4; ++f) eraseRule(h, e, refs[f], exposes[f]);
}

}  // namespace tetdrill::core::hierarchy
