// SPDX-License-Identifier: AGPL-3.0-or-later
// Neighbours of a node given by its index (neighbours.h): the Tree Table (§2.1) inside the root,
// the path across the root's faces.
#include "neighbours.h"

#include <algorithm>

namespace tetdrill::core::hierarchy {

namespace {
std::array<scheme::CrossLink, 256 * 8 * 4> flatCrossLinks() {
  std::array<scheme::CrossLink, 256 * 8 * 4> t{};
  for (int code = 0; code < 256; ++code) {
    for (int c = 0; c < 8; ++c) {
      for (int f = 0; f < 4; ++f) {
        t[(static_cast<std::size_t>(code) * 8 + static_cast<std::size_t>(c)) * 4 +
          static_cast<std::size_t>(f)] =
            scheme::crossChildTabled(static_cast<std::uint8_t>(code), c, f);
      }
    }
  }
  return t;
}
}  // namespace

const std::array<scheme::CrossLink, 256 * 8 * 4> kCrossLinks = flatCrossLinks();

bool locate(const HierarchyState& h, std::uint32_t r, std::uint64_t index, std::uint64_t& slot,
            int& depth, std::array<NbRef, 4>& refs, bool useTable) {
  std::array<std::uint8_t, kMaxDepth> digits{};
  depth = 0;
  for (std::uint64_t i = index; i > 0; i = scheme::parentIndex(i)) {
    digits[depth++] = static_cast<std::uint8_t>(scheme::childNumber(i));
  }
  std::reverse(digits.begin(), digits.begin() + depth);
  slot = r;
  for (int k = 0; k < depth; ++k) {
    const std::uint32_t s = h.pool[slot];
    if (!isInternal(s)) return false;
    slot = h.blockBase(s) + digits[k];
  }
  if (useTable && h.treeTable && depth <= h.treeTable->depth()) {
    // Tree Table (§2.1): neighbours inside the root by lookup; only faces on the root's
    // boundary follow the path into the neighbouring root.
    const TreeTable::Row row = h.treeTable->row(index);
    for (int f = 0; f < 4; ++f) {
      if (row.neighbour[f] != TreeTable::kOutsideRoot) {
        refs[f].root = r;
        refs[f].index = row.neighbour[f];
        refs[f].face = row.neighbourFace[f];
        refs[f].vmap = row.neighbourMap[f];
        continue;
      }
      // The faces of the ancestors containing face f, bottom up, then across the root face.
      std::array<std::uint8_t, kMaxDepth + 1> faces{};
      faces[depth] = static_cast<std::uint8_t>(f);
      for (int k = depth - 1; k >= 0; --k) {
        faces[k] = static_cast<std::uint8_t>(kTab.childFace[digits[k]][faces[k + 1]].parentFace);
      }
      NbRef ref = rootRef(h, r, faces[0]);
      for (int k = 0; k < depth && ref.root != kNoTet; ++k) {
        const scheme::CrossLink& link =
            scheme::crossChildTabled(scheme::vmapCode(ref.vmap), digits[k], faces[k + 1]);
        ref.index = scheme::childIndex(ref.index, link.child);
        ref.vmap = link.vmap;
        ref.face = link.vmap[faces[k + 1]];
      }
      refs[f] = ref;
    }
    return true;
  }
  refs = rootRefs(h, r);
  std::uint64_t idx = 0;
  for (int k = 0; k < depth; ++k) {
    std::array<NbRef, 4> cr;
    for (int f = 0; f < 4; ++f) cr[f] = childRef(refs, r, idx, digits[k], f);
    refs = cr;
    idx = scheme::childIndex(idx, digits[k]);
  }
  return true;
}

bool refsAgree(const HierarchyState& h, std::uint32_t r, std::uint64_t index) {
  std::uint64_t s1 = 0, s2 = 0;
  int d1 = 0, d2 = 0;
  std::array<NbRef, 4> a, b;
  const bool ok1 = locate(h, r, index, s1, d1, a, true);
  const bool ok2 = locate(h, r, index, s2, d2, b, false);
  if (ok1 != ok2 || s1 != s2) return false;
  for (int f = 0; f < 4; ++f) {
    if (a[f].root != b[f].root) return false;
    if (a[f].root == kNoTet) continue;
    if (a[f].index != b[f].index || a[f].face != b[f].face || a[f].vmap != b[f].vmap) return false;
  }
  return true;
}

}  // namespace tetdrill::core::hierarchy
