// SPDX-License-Identifier: AGPL-3.0-or-later
#include "visibility_check.h"

#include "neighbours.h"
#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill::core::hierarchy {

namespace {

// What lies across one face of a node: its same-level neighbour ref, and the node reached
// there (the neighbour itself, or a coarser leaf holding the whole region across: `coarse`).
// Carried down the walk, so no face needs a path walk from the neighbour's root.
struct Across {
  NbRef ref;
  std::uint64_t slot = 0;
  bool coarse = false;
};

// Whether live leaves cover all of face `face` of the node in `slot` (every sub-triangle down
// to the leaves).
bool coveredBelow(const HierarchyState& h, std::uint64_t slot, int face) {
  const std::uint32_t s = h.pool[slot];
  if (!isInternal(s)) return isLiveLeaf(s);
  for (int q = 0; q < 5; ++q) {
    if (q == face) continue;  // the four sub-triangles: the three corners and the centre
    const scheme::ChildFaceRef& cf = kTab.childOnFace[face][q];
    if (!coveredBelow(h, h.blockBase(s) + cf.child, cf.face)) return false;
  }
  return true;
}

struct Checker {
  const HierarchyState& h;
  std::uint32_t root = 0;
  bool bad = false;
  std::uint32_t badFaces = 0;  // the leaf's faces that disagree (0: a kMayShow hint)

  // Whether live leaves cover the region across face f of child c of a node whose faces are
  // `across` and whose children are at `base` (the Refine/Erase rules' NTree visit, by hand).
  [[nodiscard]] bool childFaceCovered(const std::array<Across, 4>& across,
                                      const std::array<std::uint8_t, 4>& codes, std::uint64_t base,
                                      int c, int f) const {
    const scheme::ChildFace& cf = kTab.childFace[c][f];
    if (cf.parentFace < 0) return coveredBelow(h, base + cf.sibling, cf.siblingMap[f]);
    const Across& p = across[cf.parentFace];
    if (p.ref.root == kNoTet) return false;  // the mesh boundary
    const std::uint32_t ps = h.pool[p.slot];
    if (p.coarse || !isInternal(ps)) return isLiveLeaf(ps);
    const scheme::CrossLink& link = crossLink(codes[cf.parentFace], c, f);
    return coveredBelow(h, h.blockBase(ps) + link.child, link.vmap[f]);
  }

  // Checks the subtree below internal node `slot` (node idx); returns whether it holds a
  // visible face.
  bool below(std::uint64_t slot, std::uint64_t idx, const std::array<Across, 4>& across) {
    const std::uint32_t s = h.pool[slot];
    std::array<NbRef, 4> refs;
    std::array<std::uint8_t, 4> codes{};
    for (int f = 0; f < 4; ++f) {
      refs[f] = across[f].ref;
      if (refs[f].root != kNoTet) codes[f] = scheme::vmapCode(refs[f].vmap);
    }
    const std::uint64_t base = h.blockBase(s);
    bool any = false;
    for (int c = 0; c < 8 && !bad; ++c) {
      const std::uint32_t cs = h.pool[base + c];
      if (!isInternal(cs)) {
        // A leaf: its bits against the states across its faces.
        if (!isLiveLeaf(cs)) continue;
        std::uint32_t want = 0;
        for (int f = 0; f < 4; ++f) {
          if (!childFaceCovered(across, codes, base, c, f)) want |= 1u << f;
        }
        const std::uint32_t have = cs & kVisMask;
        if (have != want) {
          bad = true;
          badFaces = have ^ want;
        }
        any = any || have != 0;
        continue;
      }
      // An internal child: what lies across its faces, for its own children.
      std::array<Across, 4> ca;
      for (int f = 0; f < 4; ++f) {
        Across& a = ca[f];
        childRefInto(a.ref, refs, root, idx, c, f);
        if (a.ref.root == kNoTet) continue;
        const int parentFace = kTab.childFace[c][f].parentFace;
        if (parentFace < 0) {
          a.slot = base + static_cast<std::uint64_t>(scheme::childNumber(a.ref.index));
          continue;  // a sibling in this block
        }
        const Across& p = across[parentFace];
        const std::uint32_t ps = h.pool[p.slot];
        if (p.coarse || !isInternal(ps)) {
          a.slot = p.slot;
          a.coarse = true;
        } else {
          a.slot = h.blockBase(ps) + static_cast<std::uint64_t>(scheme::childNumber(a.ref.index));
        }
      }
      any = below(base + c, scheme::childIndex(idx, c), ca) || any;
    }
    if (any && !(s & kMayShow) && !bad) bad = true;  // badFaces stays 0: the hint
    return any;
  }
};

}  // namespace

bool visibleBitsConsistent(const HierarchyState& h, std::string* why) {
  const std::uint64_t n = h.nRoots();
  for (std::uint32_t r = 0; r < n; ++r) {
    std::array<Across, 4> across;
    for (int g = 0; g < 4; ++g) {
      across[g].ref = rootRef(h, r, g);
      across[g].slot = across[g].ref.root;
    }
    Checker ck{h, r};
    const std::uint32_t s = h.pool[r];
    if (isInternal(s)) {
      ck.below(r, 0, across);
    } else if (isLiveLeaf(s)) {
      // A root leaf: across each face is a root (or the boundary), never a coarser leaf.
      std::uint32_t want = 0;
      for (int g = 0; g < 4; ++g) {
        const Across& a = across[g];
        if (a.ref.root == kNoTet || !coveredBelow(h, a.slot, a.ref.face)) want |= 1u << g;
      }
      if ((s & kVisMask) != want) {
        ck.bad = true;
        ck.badFaces = (s & kVisMask) ^ want;
      }
    }
    if (!ck.bad) continue;
    if (why) {
      *why = ck.badFaces != 0 ? "visible faces of root " + std::to_string(r) +
                                    " do not follow from the tree (face mask " +
                                    std::to_string(ck.badFaces) + ")"
                              : "root " + std::to_string(r) + " hides visible faces (kMayShow)";
    }
    return false;
  }
  return true;
}

}  // namespace tetdrill::core::hierarchy
