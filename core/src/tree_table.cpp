// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/tree_table.h"

#include <mutex>
#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::core {

TreeTable::Row TreeTable::rootRow() {
  Row r;
  for (int f = 0; f < 4; ++f) {
    r.neighbour[f] = kOutsideRoot;
    r.rootFace[f] = static_cast<std::int8_t>(f);
    r.faceLabel[f] = static_cast<std::uint8_t>(f);
  }
  r.vertices = scheme::rootLattice();
  r.sign = 1;
  return r;
}

TreeTable::Row TreeTable::childRow(const Row& parent, std::uint64_t parentIndex, int c) {
  const scheme::Tables& tab = scheme::tables();
  Row r;
  r.vertices = scheme::childLattice(parent.vertices, c);
  r.sign = static_cast<std::int8_t>(parent.sign * tab.childSign[c]);
  bool labelUsed[4] = {false, false, false, false};
  bool labelled[4] = {false, false, false, false};
  for (int f = 0; f < 4; ++f) {
    const scheme::ChildFace& cf = tab.childFace[c][f];
    if (cf.parentFace < 0) {
      r.neighbour[f] = scheme::childIndex(parentIndex, cf.sibling);
      r.neighbourFace[f] = cf.siblingMap[f];
      r.neighbourMap[f] = cf.siblingMap;
      r.rootFace[f] = -1;
      continue;
    }
    const int g = cf.parentFace;
    r.rootFace[f] = parent.rootFace[g];
    r.faceLabel[f] = parent.faceLabel[g];
    labelUsed[r.faceLabel[f]] = true;
    labelled[f] = true;
    if (parent.neighbour[g] == kOutsideRoot) {
      r.neighbour[f] = kOutsideRoot;
      continue;
    }
    const scheme::CrossLink& link =
        scheme::crossChildTabled(scheme::vmapCode(parent.neighbourMap[g]), c, f);
    r.neighbour[f] = scheme::childIndex(parent.neighbour[g], link.child);
    r.neighbourFace[f] = link.vmap[f];
    r.neighbourMap[f] = link.vmap;
  }
  // The faces inside the parent take the unused labels in increasing order.
  int next = 0;
  for (int f = 0; f < 4; ++f) {
    if (labelled[f]) continue;
    while (labelUsed[next]) ++next;
    r.faceLabel[f] = static_cast<std::uint8_t>(next);
    labelUsed[next] = true;
  }
  return r;
}

TreeTable::Row TreeTable::computeRow(std::uint64_t index) {
  std::array<int, scheme::kMaxDepth + 1> digits{};
  int d = 0;
  for (std::uint64_t i = index; i > 0; i = scheme::parentIndex(i)) {
    if (d >= scheme::kMaxDepth)
      throw InputError("tree table: node index deeper than the maximum depth");
    digits[d++] = scheme::childNumber(i);
  }
  Row r = rootRow();
  std::uint64_t idx = 0;
  for (int k = d - 1; k >= 0; --k) {
    r = childRow(r, idx, digits[k]);
    idx = scheme::childIndex(idx, digits[k]);
  }
  return r;
}

TreeTable::TreeTable(int depth) : depth_(depth) {
  if (depth < 0 || depth > 6) {
    throw InputError("tree table depth: " + std::to_string(depth) + " is out of range 0..6");
  }
  std::size_t n = 0;
  for (int k = 0, level = 1; k <= depth; ++k, level *= 8) n += static_cast<std::size_t>(level);
  rows_.resize(n);
  rows_[0] = rootRow();
  // Children of i are 8i+1..8i+8, all after i: one pass in index order fills the table.
  for (std::size_t i = 0; 8 * i + 8 < n; ++i) {
    for (int c = 0; c < 8; ++c) rows_[8 * i + 1 + c] = childRow(rows_[i], i, c);
  }
}

TreeTable::Row TreeTable::row(std::uint64_t index) const {
  if (index < rows_.size()) return rows_[index];
  return computeRow(index);
}

std::shared_ptr<const TreeTable> TreeTable::shared(int depth) {
  static std::mutex mutex;
  static std::array<std::weak_ptr<const TreeTable>, 7> cache;
  if (depth < 0 || depth > 6) {
    throw InputError("tree table depth: " + std::to_string(depth) + " is out of range 0..6");
  }
  std::lock_guard<std::mutex> lock(mutex);
  std::shared_ptr<const TreeTable> t = cache[depth].lock();
  if (!t) {
    t = std::make_shared<const TreeTable>(depth);
    cache[depth] = t;
  }
  return t;
}

}  // namespace tetdrill::core
