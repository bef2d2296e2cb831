// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: merging of the lattice points of sub-tets into one point list. A sub-tet
// vertex is a dyadic point of its root (integer barycentric weights over 2^kMaxDepth, §2.1's
// "barycenter coordinates ... with respect to the original tetrahedron"); a point shared by
// several roots gets one id and bit-identical coordinates from every root.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core::hierarchy {

// Canonical key of a lattice point: the global vertex ids with nonzero weight, sorted, and their
// weights (over 2^kMaxDepth). Every root sharing the point gives the same key.
struct PointKey {
  std::array<std::uint32_t, 4> id{kNoTet, kNoTet, kNoTet, kNoTet};
  std::array<std::uint32_t, 4> w{};
  bool operator==(const PointKey&) const = default;
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (int i = 0; i < 4; ++i) {
      h = (h ^ k.id[i]) * 1099511628211ull;
      h = (h ^ k.w[i]) * 1099511628211ull;
    }
    // splitmix64 finaliser: good low bits for the power-of-two table.
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebull;
    h ^= h >> 31;
    return static_cast<std::size_t>(h);
  }
};

inline PointKey makeKey(const std::array<std::uint32_t, 4>& tet, const scheme::Lattice& l) {
  PointKey k;
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    if (l[i] != 0) {
      k.id[n] = tet[i];
      k.w[n] = l[i];
      ++n;
    }
  }
  for (int i = 1; i < n; ++i) {
    for (int j = i; j > 0 && k.id[j - 1] > k.id[j]; --j) {
      std::swap(k.id[j - 1], k.id[j]);
      std::swap(k.w[j - 1], k.w[j]);
    }
  }
  return k;
}

// Merges points by canonical key; coordinates are computed in the key's order, so a point gets
// bit-identical coordinates from every root.
class PointMerger {
 public:
  PointMerger(const TetMesh& mesh, std::vector<double>& out) : mesh_(mesh), out_(out) {
    slots_.assign(1024, Entry{});
  }
  std::uint32_t get(const std::array<std::uint32_t, 4>& tet, const scheme::Lattice& l) {
    const PointKey k = makeKey(tet, l);
    // Open addressing with linear probing (no allocation per point).
    std::size_t mask = slots_.size() - 1;
    std::size_t i = PointKeyHash{}(k)&mask;
    while (slots_[i].value != kEmpty) {
      if (slots_[i].key == k) return slots_[i].value;
      i = (i + 1) & mask;
    }
    const auto id = static_cast<std::uint32_t>(out_.size() / 3);
    slots_[i] = {k, id};
    double x[3] = {0, 0, 0};
    for (int j = 0; j < 4 && k.id[j] != kNoTet; ++j) {
      const double w = static_cast<double>(k.w[j]) / static_cast<double>(scheme::kLatticeOne);
      for (int d = 0; d < 3; ++d) x[d] += w * mesh_.points[3 * std::size_t{k.id[j]} + d];
    }
    out_.insert(out_.end(), {x[0], x[1], x[2]});
    if (++count_ * 2 > slots_.size()) grow();
    return id;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  struct Entry {
    PointKey key;
    std::uint32_t value = kEmpty;
  };
  void grow() {
    std::vector<Entry> old(slots_.size() * 2, Entry{});
    old.swap(slots_);
    const std::size_t mask = slots_.size() - 1;
    for (const Entry& e : old) {
      if (e.value == kEmpty) continue;
      std::size_t i = PointKeyHash{}(e.key) & mask;
      while (slots_[i].value != kEmpty) i = (i + 1) & mask;
      slots_[i] = e;
    }
  }
  const TetMesh& mesh_;
  std::vector<double>& out_;
  std::vector<Entry> slots_;
  std::size_t count_ = 0;
};

}  // namespace tetdrill::core::hierarchy
