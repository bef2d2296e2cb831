// SPDX-License-Identifier: AGPL-3.0-or-later
// Red refinement of a tetrahedron into 8 children with Bey's vertex ordering (J. Bey, "Tetrahedral
// grid refinement", Computing 55, 1995), and the combinatorial tables the hierarchy needs
// (paper §2.1: which child face lies on which parent face, sibling adjacency, crossing a face).
//
// Conventions: a node has vertex slots 0..3; face f is opposite vertex f and its face slots are
// the vertex slots other than f in increasing order. A child's vertex is a pair (a, b) of parent
// vertex slots: the parent vertex a when a == b, else the midpoint of edge ab. Children are always
// subdivided in their own vertex order, which keeps every descendant in at most 3 similarity
// classes (Bey). Face numbering: the paper wants a child face lying on parent face i to be face i
// of the child too; Bey's order gives that for the corner children C0..C3 but not for the inner
// children C4..C7, so instead of renumbering we record for every (child, face) the parent face it
// lies on (ChildFace::parentFace): that is the per-node face-label permutation, and the labels of
// a node w.r.t. its root follow by composing it along the path (TreeTable stores them).
#pragma once
#include <array>
#include <cstdint>

namespace tetdrill::core::scheme {

/// Deepest supported level: barycentric lattice coordinates are integers over 2^kMaxDepth.
inline constexpr int kMaxDepth = 20;
/// Lattice denominator 2^kMaxDepth.
inline constexpr std::uint32_t kLatticeOne = 1u << kMaxDepth;

/// A child vertex: parent vertex a (a == b) or the midpoint of parent edge ab (a < b).
struct VertexPair {
  std::uint8_t a = 0;
  std::uint8_t b = 0;
  bool operator==(const VertexPair&) const = default;
};

/// The 8 children (Bey): C0..C3 corner tets, C4..C7 from the inner octahedron (diagonal x02-x13).
inline constexpr std::array<std::array<VertexPair, 4>, 8> kChildVertices = {{
    {{{0, 0}, {0, 1}, {0, 2}, {0, 3}}},
    {{{0, 1}, {1, 1}, {1, 2}, {1, 3}}},
    {{{0, 2}, {1, 2}, {2, 2}, {2, 3}}},
    {{{0, 3}, {1, 3}, {2, 3}, {3, 3}}},
    {{{0, 1}, {0, 2}, {0, 3}, {1, 3}}},
    {{{0, 1}, {0, 2}, {1, 2}, {1, 3}}},
    {{{0, 2}, {0, 3}, {1, 3}, {2, 3}}},
    {{{0, 2}, {1, 2}, {1, 3}, {2, 3}}},
}};

/// Index of the centre sub-triangle of a face (the corner sub-triangles are named by the parent
/// vertex slot at their corner).
inline constexpr std::uint8_t kCentre = 4;

/// Where a child's face lies.
struct ChildFace {
  int parentFace = -1;       ///< parent face it lies on, -1 for a face inside the parent
  std::uint8_t sub = 0;      ///< on a parent face: corner vertex slot of the parent, or kCentre
  std::uint8_t sibling = 0;  ///< inside: the sibling sharing the face
  std::array<std::uint8_t, 4>
      siblingMap{};  ///< inside: our vertex slot -> sibling's slot; [face] = sibling's face
};

/// A (child, face) pair.
struct ChildFaceRef {
  std::uint8_t child = 0;
  std::uint8_t face = 0;
};

/// Tables derived once from kChildVertices.
struct Tables {
  std::array<std::array<ChildFace, 4>, 8> childFace{};
  /// childOnFace[g][s]: the child whose face lies on parent face g at sub-triangle s (vertex slot
  /// of the parent != g, or kCentre), and that face's index.
  std::array<std::array<ChildFaceRef, 5>, 4> childOnFace{};
  /// +1 when the child has the parent's orientation, -1 when mirrored.
  std::array<int, 8> childSign{};
};

/// The tables (computed on first use, thread-safe).
const Tables& tables();

/// Vertex slot of face slot k of face f.
constexpr int faceSlotToVertex(int f, int k) { return k < f ? k : k + 1; }

/// Node index helpers: root 0, children of i are 8i+1..8i+8, parent of i > 0 is (i-1)/8.
constexpr std::uint64_t childIndex(std::uint64_t i, int c) {
  return 8 * i + 1 + static_cast<std::uint64_t>(c);
}
constexpr std::uint64_t parentIndex(std::uint64_t i) { return (i - 1) / 8; }
constexpr int childNumber(std::uint64_t i) { return static_cast<int>((i - 1) % 8); }
/// Depth of a node index (root 0).
constexpr int depthOf(std::uint64_t i) {
  int d = 0;
  while (i > 0) {
    i = (i - 1) / 8;
    ++d;
  }
  return d;
}

/// Crossing a face into a neighbour: our element (a child, or a virtual sub-triangle of our face)
/// has positions whose points are `ourPairs` in the frame of our parent-level element; `pvmap`
/// maps that frame's vertex slots to the neighbour parent's slots (pvmap[parentFace] is the
/// neighbour's face). Returns the neighbour's child across our face and the new map
/// (vmap[ourFace] = the neighbour child's face).
struct CrossLink {
  std::uint8_t child = 0;
  std::array<std::uint8_t, 4> vmap{};
};
CrossLink crossChild(const std::array<std::uint8_t, 4>& pvmap, int parentFace,
                     const std::array<VertexPair, 4>& ourPairs, int ourFace);

/// crossChild for a real child (ourPairs = kChildVertices[c], ourFace = f on parent face
/// childFace[c][f].parentFace), precomputed for every vertex map: O(1) in the hot loops.
/// pvmapCode = pvmap[0] | pvmap[1] << 2 | pvmap[2] << 4 | pvmap[3] << 6.
const CrossLink& crossChildTabled(std::uint8_t pvmapCode, int c, int f);
inline std::uint8_t vmapCode(const std::array<std::uint8_t, 4>& m) {
  return static_cast<std::uint8_t>(m[0] | (m[1] << 2) | (m[2] << 4) | (m[3] << 6));
}

/// The pairs of a virtual sub-triangle s (vertex slot or kCentre) of face f, by position
/// (position f unused).
std::array<VertexPair, 4> subTrianglePairs(int f, int s);

/// Lattice barycentric coordinates (integers over kLatticeOne) of node vertices w.r.t. the root.
using Lattice = std::array<std::uint32_t, 4>;
/// Vertices of a child from the parent's vertices.
std::array<Lattice, 4> childLattice(const std::array<Lattice, 4>& parent, int child);
/// The root's own lattice vertices (unit vectors).
std::array<Lattice, 4> rootLattice();

}  // namespace tetdrill::core::scheme
