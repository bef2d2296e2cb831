// SPDX-License-Identifier: AGPL-3.0-or-later
// The paper's Tree Table (§2.1): everything about a node that follows from the subdivision scheme
// alone, indexed by node index (root 0, children of i are 8i+1..8i+8), precomputed up to a depth
// and computed from the node's path below it (both give the same rows; tested).
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill::core {

/// Static per-node data of a hierarchy, the same for every root tet.
class TreeTable {
 public:
  /// Neighbour index of a face that lies on the root's boundary (the neighbour is in another root).
  static constexpr std::uint64_t kOutsideRoot = ~std::uint64_t{0};

  /// One row (one node).
  struct Row {
    /// Same-level neighbour inside the root across face f, or kOutsideRoot.
    std::array<std::uint64_t, 4> neighbour{};
    /// The neighbour's face on the shared triangle.
    std::array<std::uint8_t, 4> neighbourFace{};
    /// Vertex map across face f: our vertex slot k -> the neighbour's slot ([f] =
    /// neighbourFace[f]).
    std::array<std::array<std::uint8_t, 4>, 4> neighbourMap{};
    /// Root face (0..3) that face f lies on, -1 when inside the root.
    std::array<std::int8_t, 4> rootFace{};
    /// Face labels, a permutation of 0..3: a face lying on a parent face carries the parent
    /// face's label (so a face on root face g has label g: the paper's face-index property
    /// expressed as a permutation, because Bey's order does not give it for inner children).
    std::array<std::uint8_t, 4> faceLabel{};
    /// Barycentric coordinates of the 4 vertices w.r.t. the root, integers over 2^kMaxDepth
    /// (exact, unlike the paper's floats).
    std::array<scheme::Lattice, 4> vertices{};
    /// +1 when the node has the root's orientation, -1 when mirrored.
    std::int8_t sign = 1;
    bool operator==(const Row&) const = default;
  };

  /// Precomputes rows for every node of depth <= depth (0..6; depth 6 is 299593 rows of 128 bytes).
  explicit TreeTable(int depth);

  [[nodiscard]] int depth() const { return depth_; }
  /// Number of precomputed rows, (8^(depth+1) - 1) / 7.
  [[nodiscard]] std::size_t size() const { return rows_.size(); }
  /// The row of a node: tabled when depth(index) <= depth(), else computed from the path.
  [[nodiscard]] Row row(std::uint64_t index) const;
  /// The row computed from the node's path (root to node), for any depth <= kMaxDepth.
  [[nodiscard]] static Row computeRow(std::uint64_t index);
  /// The row of child c from its parent's row (one step of both computations).
  [[nodiscard]] static Row childRow(const Row& parent, std::uint64_t parentIndex, int c);
  /// The root's row.
  [[nodiscard]] static Row rootRow();
  /// A shared table for a depth (built once per depth, thread-safe).
  static std::shared_ptr<const TreeTable> shared(int depth);

 private:
  int depth_ = 0;
  std::vector<Row> rows_;
};

}  // namespace tetdrill::core
