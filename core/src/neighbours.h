// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: same-level neighbours across a face (paper §2.1: adj(t, i), the node at the
// same level sharing face i, and its face j on the shared triangle). The erosion walk and the
// surface walks take them from the parent's (childRef, one table lookup per face); locate() finds
// them for a node given by index, through the Tree Table (see doc/02-erosion.md, "Tree Table").
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>

#include "hierarchy_state.h"

namespace tetdrill::core::hierarchy {

// The neighbour of root r across its face g (in the adjacent root), or a boundary ref.
inline NbRef rootRef(const HierarchyState& h, std::uint32_t r, int g) {
  const Adjacency::Entry& e = h.adj.faces[r][g];
  NbRef ref;
  if (e.tet == kNoTet) return ref;
  ref.root = e.tet;
  ref.face = e.face;
  ref.index = 0;
  for (int k = 0; k < 3; ++k) {
    ref.vmap[scheme::faceSlotToVertex(g, k)] =
        static_cast<std::uint8_t>(scheme::faceSlotToVertex(e.face, e.perm[k]));
  }
  ref.vmap[g] = e.face;
  return ref;
}

inline std::array<NbRef, 4> rootRefs(const HierarchyState& h, std::uint32_t r) {
  return {rootRef(h, r, 0), rootRef(h, r, 1), rootRef(h, r, 2), rootRef(h, r, 3)};
}

// Same-level neighbour of child c across its face f, from the parent's neighbours: a sibling for
// a face inside the parent, else a child of the parent's neighbour.
// scheme::crossChildTabled as a flat table here, indexed (pvmapCode * 8 + c) * 4 + f: the hot
// loops look it up inline (the scheme's is behind a call and a static guard).
extern const std::array<scheme::CrossLink, 256 * 8 * 4> kCrossLinks;
inline const scheme::CrossLink& crossLink(std::uint8_t pvmapCode, int c, int f) {
  return kCrossLinks[(std::size_t{pvmapCode} * 8 + static_cast<std::size_t>(c)) * 4 +
                     static_cast<std::size_t>(f)];
}

// The two cases of a child's ref across face f, written in place, field by field (LazyRefs fills
// its refs so): a ref built aside and copied whole made every later read of it wait for the
// partial stores (store-to-load forwarding). Inside the parent: the sibling sharing the face.
inline void siblingRefInto(NbRef& ref, const scheme::ChildFace& cf, std::uint32_t ourRoot,
                           std::uint64_t parentIdx, int f) {
  ref.root = ourRoot;
  ref.face = cf.siblingMap[static_cast<std::size_t>(f)];
  ref.vmap = cf.siblingMap;
  ref.index = scheme::childIndex(parentIdx, cf.sibling);
}
// On the parent's face whose neighbour is p: a child of p, or the mesh boundary.
inline void crossRefInto(NbRef& ref, const NbRef& p, int c, int f) {
  if (p.root == kNoTet) {
    ref.root = kNoTet;  // a boundary ref, as NbRef{}
    ref.face = 0;
    ref.vmap = {};
    ref.index = 0;
    return;
  }
  const scheme::CrossLink& link = crossLink(scheme::vmapCode(p.vmap), c, f);
  ref.root = p.root;
  ref.face = link.vmap[static_cast<std::size_t>(f)];
  ref.vmap = link.vmap;
  ref.index = scheme::childIndex(p.index, link.child);
}

// Same-level neighbour of child c across its face f, from the parent's neighbours.
inline void childRefInto(NbRef& ref, const std::array<NbRef, 4>& parentRefs, std::uint32_t ourRoot,
                         std::uint64_t parentIdx, int c, int f) {
  const scheme::ChildFace& cf = kTab.childFace[c][f];
  if (cf.parentFace < 0) {
    siblingRefInto(ref, cf, ourRoot, parentIdx, f);
  } else {
    crossRefInto(ref, parentRefs[static_cast<std::size_t>(cf.parentFace)], c, f);
  }
}
// The parent face that face f of child c lies on, or -1 inside the parent (ChildFace::parentFace,
// at compile time: a face lies on parent face g iff none of its 3 points touches vertex g).
constexpr int childParentFace(int c, int f) {
  int on = -1;
  for (int g = 0; g < 4; ++g) {
    bool all = true;
    for (int k = 0; k < 4; ++k) {
      const scheme::VertexPair v =
          scheme::kChildVertices[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)];
      if (k != f && (v.a == g || v.b == g)) all = false;
    }
    if (all) on = g;
  }
  return on;
}
// childRefInto with the child and the face known at compile time: whether the face lies inside
// the parent is then no branch (childRefsInto).
template <int C, int F>
inline void childRefIntoFixed(NbRef& ref, const std::array<NbRef, 4>& parentRefs,
                              std::uint32_t ourRoot, std::uint64_t parentIdx) {
  constexpr int kParentFace = childParentFace(C, F);
  if constexpr (kParentFace < 0) {
    siblingRefInto(ref, kTab.childFace[C][F], ourRoot, parentIdx, F);
  } else {
    crossRefInto(ref, parentRefs[kParentFace], C, F);
  }
}
template <int C>
inline void childRefsIntoFixed(std::array<NbRef, 4>& out, const std::array<NbRef, 4>& parentRefs,
                               std::uint32_t ourRoot, std::uint64_t parentIdx) {
  childRefIntoFixed<C, 0>(out[0], parentRefs, ourRoot, parentIdx);
  childRefIntoFixed<C, 1>(out[1], parentRefs, ourRoot, parentIdx);
  childRefIntoFixed<C, 2>(out[2], parentRefs, ourRoot, parentIdx);
  childRefIntoFixed<C, 3>(out[3], parentRefs, ourRoot, parentIdx);
}
// The 4 same-level neighbours of child c, as childRefInto for f = 0..3 gives them, with one
// switch on c instead of a branch per face (a compiled jump table: a fold of 8 tests of c was
// 3 % slower on the box).
inline void childRefsInto(std::array<NbRef, 4>& out, const std::array<NbRef, 4>& parentRefs,
                          std::uint32_t ourRoot, std::uint64_t parentIdx, int c) {
  // clang-format off
  switch (c) {
    case 0: return childRefsIntoFixed<0>(out, parentRefs, ourRoot, parentIdx);
    case 1: return childRefsIntoFixed<1>(out, parentRefs, ourRoot, parentIdx);
    case 2: return childRefsIntoFixed<2>(out, parentRefs, ourRoot, parentIdx);
    case 3: return childRefsIntoFixed<3>(out, parentRefs, ourRoot, parentIdx);
    case 4: return childRefsIntoFixed<4>(out, parentRefs, ourRoot, parentIdx);
    case 5: return childRefsIntoFixed<5>(out, parentRefs, ourRoot, parentIdx);
    case 6: return childRefsIntoFixed<6>(out, parentRefs, ourRoot, parentIdx);
    default: return childRefsIntoFixed<7>(out, parentRefs, ourRoot, parentIdx);
  }
  // clang-format on
}
inline NbRef childRef(const std::array<NbRef, 4>& parentRefs, std::uint32_t ourRoot,
                      std::uint64_t parentIdx, int c, int f) {
  NbRef ref;
  childRefInto(ref, parentRefs, ourRoot, parentIdx, c, f);
  return ref;
}

// Depth of a node index, without a loop: the first index of depth d is (8^d - 1) / 7, so
// 7 i + 1 lies in [8^d, 8^(d+1)).
inline int indexDepth(std::uint64_t index) {
  return (static_cast<int>(std::bit_width(7 * index + 1)) - 1) / 3;
}
// Index minus the first index of its depth: the node's digits below the root, in base 8.
inline std::uint64_t indexOffset(std::uint64_t index, int depth) {
  return index - ((std::uint64_t{1} << (3 * depth)) - 1) / 7;
}

// The walk from `root` to its node (depth, offset) as far as instantiated, written once for
// resolvePath(), resolveSlot() and the Erase rule (which knows the depth): returns the depth
// reached (the digits are offset's, in base 8). kRecordSlots: out[k] is set to the node at depth k
// for each k <= the depth reached; otherwise only out[0], to the node reached (the stores on the
// way compile away).
template <bool kRecordSlots>
inline int walkPathFrom(const HierarchyState& h, std::uint32_t root, int depth,
                        std::uint64_t offset, std::uint64_t* out) {
  const std::uint64_t nRoots = h.nRoots();
  std::uint64_t slot = root;
  if constexpr (kRecordSlots) out[0] = slot;
  int shift = 3 * depth;
  int k = 0;
  for (; k < depth; ++k) {
    const std::uint32_t s = h.pool[slot];
    if (!isInternal(s)) break;
    shift -= 3;
    slot = nRoots + 8 * std::uint64_t{s & kBlockMask} + ((offset >> shift) & 7u);
    if constexpr (kRecordSlots) out[k + 1] = slot;
  }
  if constexpr (!kRecordSlots) out[0] = slot;
  return k;
}
// walkPathFrom to ref.index, whose depth and offset it sets.
template <bool kRecordSlots>
inline int walkPath(const HierarchyState& h, const NbRef& ref, int& depth, std::uint64_t& offset,
                    std::uint64_t* out) {
  depth = indexDepth(ref.index);
  offset = indexOffset(ref.index, depth);
  return walkPathFrom<kRecordSlots>(h, ref.root, depth, offset, out);
}

// resolve() without loops over the digits: walks root -> ref.index as far as instantiated and
// sets slots[k] to the node at depth k for k <= the depth reached, which it returns; `depth`
// and `offset` become those of ref.index (the digits are offset's, in base 8).
inline int resolvePath(const HierarchyState& h, const NbRef& ref, int& depth, std::uint64_t& offset,
                       std::uint64_t* slots) {
  return walkPath<true>(h, ref, depth, offset, slots);
}

// resolve() for a walk that needs only the slot reached, its depth and ref.index's depth (the
// visible-surface walk's neighbours): resolvePath() without keeping the slots on the way. The
// same slot, reached and depth as resolve() (tests/core/test_surface_walk_resolve.cpp).
inline std::uint64_t resolveSlot(const HierarchyState& h, const NbRef& ref, int& reached,
                                 int& depth) {
  std::uint64_t offset = 0, slot = 0;
  reached = walkPath<false>(h, ref, depth, offset, &slot);
  return slot;
}

// The child number taken below depth k on the path to the node (depth, offset).
inline int pathDigit(std::uint64_t offset, int depth, int k) {
  return static_cast<int>(offset >> (3 * (depth - 1 - k)) & 7u);
}

// The render cells (cellsOfPath) of the depth-d node on the path to (depth, offset).
inline std::uint64_t cellsOfOffset(std::uint64_t offset, int depth, int d) {
  if (d <= 0) return kAllRenderCells;
  if (d == 1) return std::uint64_t{0xFF} << (8 * pathDigit(offset, depth, 0));
  return std::uint64_t{1} << (8 * pathDigit(offset, depth, 0) + pathDigit(offset, depth, 1));
}

// Walks root -> ref.index as far as instantiated (the first part of NTree(ref): the path from
// the root). Returns the slot reached and sets `reached` to its depth and `depth` to the depth
// of ref.index; digits[k] is the child number taken below depth k.
inline std::uint64_t resolve(const HierarchyState& h, const NbRef& ref, int& reached, int& depth,
                             std::array<std::uint8_t, kMaxDepth>& digits) {
  depth = 0;
  std::uint64_t i = ref.index;
  std::array<std::uint8_t, kMaxDepth> rev{};
  while (i > 0) {
    rev[depth++] = static_cast<std::uint8_t>(scheme::childNumber(i));
    i = scheme::parentIndex(i);
  }
  for (int k = 0; k < depth; ++k) digits[k] = rev[depth - 1 - k];
  std::uint64_t slot = ref.root;
  for (int k = 0; k < depth; ++k) {
    const std::uint32_t s = h.pool[slot];
    if (!isInternal(s)) {
      reached = k;
      return slot;
    }
    slot = h.blockBase(s) + digits[k];
  }
  reached = depth;
  return slot;
}

// Slot and same-level neighbours of node `index` of root r; false when the node is not
// instantiated. useTable: inside the root the neighbours come from the Tree Table's row (up to
// its depth); otherwise, and for the faces on the root's boundary, from the path.
bool locate(const HierarchyState& h, std::uint32_t r, std::uint64_t index, std::uint64_t& slot,
            int& depth, std::array<NbRef, 4>& refs, bool useTable = true);

// Self-check: locate() through the Tree Table and through the path agree for the node.
bool refsAgree(const HierarchyState& h, std::uint32_t r, std::uint64_t index);

}  // namespace tetdrill::core::hierarchy
