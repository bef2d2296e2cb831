// SPDX-License-Identifier: AGPL-3.0-or-later
// Fragments: connected components of the remaining material, live leaves joined through shared,
// covered faces (union-find over the frontier), and the removal of components that are too small
// (a bone chip that came loose).
#include "fragments.h"

#include <algorithm>
#include <functional>

#include "neighbours.h"
#include "protection_walk.h"
#include "surface_walk.h"
#include "visibility.h"

namespace tetdrill::core::hierarchy {

namespace {

struct LeafRef {
  std::uint32_t root;
  std::uint64_t index;
  int depth;
};

// Calls fn(slot) for each live leaf of the face region (slot, face).
template <class Fn>
void forLiveOnFace(const HierarchyState& h, std::uint64_t slot, int face, Fn& fn) {
  const std::uint32_t s = h.pool[slot];
  if (!isInternal(s)) {
    if (!(s & kErased)) fn(slot);
    return;
  }
  const std::uint64_t base = h.blockBase(s);
  const auto& cof = kTab.childOnFace[face];
  for (int q = 0; q < 5; ++q) {
    if (q != face) forLiveOnFace(h, base + cof[q].child, cof[q].face, fn);
  }
}

}  // namespace

FragmentReport fragments(HierarchyState& h, double minVolume, StepResult* removed) {
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::vector<std::uint32_t> leafOfSlot(h.pool.size(), kNone);
  std::vector<LeafRef> leaves;
  for (std::uint32_t r = 0; r < h.nRoots(); ++r) {
    forEachLiveLeaf(h, r, false, [&](const LeafVisit& v) {
      leafOfSlot[v.slot] = static_cast<std::uint32_t>(leaves.size());
      leaves.push_back({r, v.index, v.depth});
    });
  }
  std::vector<std::uint32_t> parent(leaves.size());
  for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  auto unite = [&](std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (std::uint32_t r = 0; r < h.nRoots(); ++r) {
    forEachLiveLeaf(h, r, true, [&](const LeafVisit& v) {
      const std::uint32_t me = leafOfSlot[v.slot];
      for (int f = 0; f < 4; ++f) {
        const NbRef& ref = v.refs[f];
        if (ref.root == kNoTet) continue;
        int reached = 0, depth = 0;
        std::array<std::uint8_t, kMaxDepth> digits{};
        const std::uint64_t slot = resolve(h, ref, reached, depth, digits);
        auto join = [&](std::uint64_t other) { unite(me, leafOfSlot[other]); };
        if (reached < depth) {
          if (isLiveLeaf(h.pool[slot])) join(slot);
        } else {
          forLiveOnFace(h, slot, ref.face, join);
        }
      }
    });
  }
  std::vector<double> vol(leaves.size(), 0.0);
  for (std::uint32_t i = 0; i < leaves.size(); ++i) {
    const LeafRef& l = leaves[i];
    vol[find(i)] += h.rootVolume[l.root] * static_cast<double>(unitsAt(l.depth)) * kUnitScale;
  }
  // Safe planning: a chip with a leaf that may lie within a margin stays (protection.h).
  std::vector<std::uint8_t> keep;
  if (h.protection && minVolume > 0) {
    keep.assign(leaves.size(), 0);
    for (std::uint32_t r = 0; r < h.nRoots(); ++r) {
      forEachLiveLeaf(h, r, false, [&](const LeafVisit& v) {
        const std::uint32_t c = find(leafOfSlot[v.slot]);
        if (vol[c] < minVolume && !keep[c] && !h.protection->isFree(leafCorners(h, r, v.lat)))
          keep[c] = 1;
      });
    }
  }
  FragmentReport rep;
  std::vector<std::uint32_t> small;
  for (std::uint32_t i = 0; i < leaves.size(); ++i) {
    if (find(i) != i) continue;
    if (minVolume > 0 && vol[i] < minVolume && (keep.empty() || !keep[i])) {
      small.push_back(i);
    } else {
      rep.volumesMm3.push_back(vol[i]);
    }
  }
  std::stable_sort(rep.volumesMm3.begin(), rep.volumesMm3.end(), std::greater<double>());
  StepResult res;
  if (!small.empty()) {
    std::vector<std::uint8_t> drop(leaves.size(), 0);
    for (std::uint32_t c : small) drop[c] = 1;
    h.step = &res;
    h.clearChanged();
    for (std::uint32_t i = 0; i < leaves.size(); ++i) {
      if (!drop[find(i)]) continue;
      std::uint64_t slot = 0;
      int depth = 0;
      std::array<NbRef, 4> refs;
      if (locate(h, leaves[i].root, leaves[i].index, slot, depth, refs) &&
          isLiveLeaf(h.pool[slot])) {
        eraseLeaf(h, leaves[i].root, slot, leaves[i].index, depth, refs);
      }
    }
    h.step = nullptr;
    h.takeChanged(res);
    h.forgetSweep();  // erased by index: blocks may be left uncollapsed (erosion_sweep.h)
  }
  if (removed) *removed = std::move(res);
  return rep;
}

}  // namespace tetdrill::core::hierarchy
