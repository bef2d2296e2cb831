// SPDX-License-Identifier: AGPL-3.0-or-later
// The shared state of the erosion engine: set-up and the counters read from it (hierarchy_state.h).
#include "hierarchy_state.h"

#include <cmath>

namespace tetdrill::core::hierarchy {

void HierarchyState::markCellsSizing(std::uint32_t r, std::uint64_t cells) {
  markChanged(r);
  if (changedCellBits.size() != nRoots()) changedCellBits.assign(nRoots(), 0);
  changedCellBits[r] |= cells;
}

void HierarchyState::init() {
  adj = buildAdjacency(mesh);
  const std::uint32_t n = nRoots();
  pool.assign(n, 0);
  liveUnits.assign(n, unitsAt(0));
  rootVolume.resize(n);
  initialVolume = 0.0;
  for (std::uint32_t r = 0; r < n; ++r) {
    const auto& t = mesh.tets[r];
    rootVolume[r] =
        signedVolume(mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]), mesh.point(t[3]));
    initialVolume += rootVolume[r];
    // §2.1: at first the frontier is the root, and its visible faces are those on no other tet.
    std::uint32_t vis = 0;
    for (int f = 0; f < 4; ++f) {
      if (adj.faces[r][f].tet == kNoTet) vis |= 1u << f;
    }
    pool[r] = vis;
  }
  grid.build(mesh);
  coordBound = 0.0;
  for (const double x : mesh.points) coordBound = std::max(coordBound, std::abs(x));
}

std::uint64_t HierarchyState::liveUnitsBelow(std::uint64_t slot, int depth) const {
  const std::uint32_t s = pool[slot];
  if (!isInternal(s)) return (s & kErased) ? 0 : unitsAt(depth);
  std::uint64_t sum = 0;
  const std::uint64_t base = blockBase(s);
  for (int c = 0; c < 8; ++c) sum += liveUnitsBelow(base + c, depth + 1);
  return sum;
}

bool HierarchyState::hasVisible(std::uint64_t slot) const {
  const std::uint32_t s = pool[slot];
  if (!isInternal(s)) return isLiveLeaf(s) && (s & kVisMask) != 0;
  if (!(s & kMayShow)) return false;
  for (int c = 0; c < 8; ++c) {
    if (hasVisible(blockBase(s) + c)) return true;
  }
  return false;
}

bool HierarchyState::hasUncollapsedErased() const {
  // An internal node whose leaves are all erased has such a node with 8 erased leaves below it.
  std::vector<std::uint64_t> stack;
  for (std::uint32_t r = 0; r < nRoots(); ++r) {
    if (isInternal(pool[r])) stack.push_back(r);
  }
  while (!stack.empty()) {
    const std::uint64_t base = blockBase(pool[stack.back()]);
    stack.pop_back();
    bool allErased = true;
    for (int c = 0; c < 8; ++c) {
      const std::uint32_t s = pool[base + c];
      if (isInternal(s)) stack.push_back(base + c);
      allErased = allErased && isErased(s);
    }
    if (allErased) return true;
  }
  return false;
}

double HierarchyState::remaining() const {
  double sum = 0.0;
  for (std::uint32_t r = 0; r < nRoots(); ++r) {
    sum += rootVolume[r] * static_cast<double>(liveUnits[r]) * kUnitScale;
  }
  return sum;
}

HierarchyStats HierarchyState::stats() const {
  HierarchyStats st;
  st.nodes = pool.size() - 8 * freeBlocks.size();
  for (std::uint32_t r = 0; r < nRoots(); ++r) countLeaves(r, st);
  st.bytes =
      pool.capacity() * sizeof(std::uint32_t) + freeBlocks.capacity() * sizeof(std::uint32_t) +
      liveUnits.capacity() * sizeof(std::uint64_t) + planes.capacity() * sizeof(std::uint32_t);
  st.bytesPerNode = st.nodes ? static_cast<double>(st.bytes) / static_cast<double>(st.nodes) : 0.0;
  return st;
}

void HierarchyState::countLeaves(std::uint64_t slot, HierarchyStats& st) const {
  const std::uint32_t s = pool[slot];
  if (!isInternal(s)) {
    ++st.leaves;
    if (!(s & kErased)) {
      ++st.liveLeaves;
      st.visibleFaces += static_cast<std::uint64_t>(__builtin_popcount(s & kVisMask));
    }
    return;
  }
  const std::uint64_t base = blockBase(s);
  for (int c = 0; c < 8; ++c) countLeaves(base + c, st);
}

}  // namespace tetdrill::core::hierarchy
