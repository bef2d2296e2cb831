// SPDX-License-Identifier: AGPL-3.0-or-later
// Refine and Erase with the paper's visibility rules (visibility.h, §2.1).
#include "visibility.h"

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

// The Refine rule's visit: NTree(ref) meets no erased leaf (the face on our side is covered).
bool ntreeCovered(const HierarchyState& h, const NbRef& ref) {
  int reached = 0, depth = 0;
  std::array<std::uint8_t, kMaxDepth> digits{};
  const std::uint64_t slot = resolve(h, ref, reached, depth, digits);
  if (reached < depth) return (h.pool[slot] & kErased) == 0;
  return ntreeLive<false>(h, slot, ref.face);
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

// Erase rule (§2.1) for one face of an erased node: the leaves of NTree(adj(t,i), j) become
// visible. `exposes`: material on our side of the face was live until now, so the neighbour's
// exposed part grows even where its visible bits were already set (a face partly exposed
// before): its render cells change.
void eraseRule(HierarchyState& h, const NbRef& ref, bool exposes) {
  if (ref.root == kNoTet) return;
  int reached = 0, depth = 0;
  std::array<std::uint8_t, kMaxDepth> digits{};
  const std::uint64_t slot = resolve(h, ref, reached, depth, digits);
  bool any = false;
  bool grew = false;
  if (reached < depth) {
    // A coarser leaf covers the neighbour: find its face that contains ours.
    int face = ref.face;
    for (int k = depth - 1; k >= reached; --k) {
      face = kTab.childFace[digits[k]][face].parentFace;
    }
    const std::uint32_t s = h.pool[slot];
    if (face >= 0 && isLiveLeaf(s)) {
      if (!(s & (1u << face))) {
        h.pool[slot] = s | (1u << face);
        any = true;
      } else {
        grew = exposes;
      }
    }
  } else {
    bool live = false;
    any = ntreeSetVisible(h, slot, ref.face, live);
    grew = !any && exposes && live;
  }
  if (any || grew) h.markCells(ref.root, cellsOfPath(digits.data(), std::min(reached, depth)));
  if (any) {
    std::uint64_t p = ref.root;
    for (int k = 0; k < reached; ++k) {
      h.pool[p] |= kMayShow;
      p = h.blockBase(h.pool[p]) + digits[k];
    }
  }
}

// Refine rule (§2.1): the visible bits of child c of a node with visible bits `vis`.
std::uint32_t refineRule(const HierarchyState& h, std::uint32_t r, std::uint64_t idx,
                         const std::array<NbRef, 4>& refs, std::uint32_t vis, int c) {
  std::uint32_t bits = 0;
  for (int f = 0; f < 4; ++f) {
    const int g = kTab.childFace[c][f].parentFace;
    // A face inside the parent, or on a hidden face of it, is hidden.
    if (g < 0 || !(vis & (1u << g))) continue;
    if (refs[g].root == kNoTet) {
      bits |= 1u << f;
      continue;
    }
    if (!ntreeCovered(h, childRef(refs, r, idx, c, f))) bits |= 1u << f;
  }
  return bits;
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

}  // namespace

void refine(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
            const std::array<NbRef, 4>& refs) {
  const std::uint32_t vis = h.pool[slot] & kVisMask;
  const std::uint64_t b = h.allocBlock();
  const std::uint64_t base = h.nRoots() + 8 * b;
  std::uint32_t mayShowBit = 0;
  for (int c = 0; c < 8; ++c) {
    const std::uint32_t bits = refineRule(h, r, idx, refs, vis, c);
    h.pool[base + c] = bits;
    if (bits) mayShowBit = kMayShow;
  }
  h.pool[slot] = kInternal | mayShowBit | static_cast<std::uint32_t>(b);
  if (h.step) ++h.step->refinedNodes;
}

void eraseLeaf(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
               const std::array<NbRef, 4>& refs) {
  h.pool[slot] = kErased;
  h.countErased(r, depth);
  h.markCells(r, cellsOfIndex(idx, depth));
  for (int f = 0; f < 4; ++f) eraseRule(h, refs[f], true);
}

void eraseSubtree(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                  int depth, const std::array<NbRef, 4>& refs) {
  bool exposes[4];
  for (int f = 0; f < 4; ++f) exposes[f] = ntreeLive<true>(h, slot, f);
  eraseBelow(h, r, slot, depth);
  h.markCells(r, cellsOfIndex(idx, depth));
  for (int f = 0; f < 4; ++f) eraseRule(h, refs[f], exposes[f]);
}

}  // namespace tetdrill::core::hierarchy
