// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: the paper's two operations on the frontier, Refine and Erase (§2.1), with
// the visibility rules that keep the visible bits of the frontier exact:
//  - Refine rule: a child face on a visible face of the parent is visible iff the NTree visit on
//    the other side meets an erased leaf (or the face is on the mesh boundary);
//  - Erase rule: when a node is erased, the leaves of NTree(adj(t, i), j) become visible.
// NTree(t, i) (§2.1) is the path from the root to t plus t's subtree restricted to the nodes with
// a face on (t, i); it is never built, only visited (resolvePath() walks the path, the ntree*
// functions of visibility.cpp the subtree). The Erase rule takes a sibling across a face inside
// the parent from the erased node's block without a walk, and Refine walks to the neighbour
// across each visible face of the node once for its 8 children.
#pragma once
#include <array>
#include <cstdint>

#include "hierarchy_state.h"

namespace tetdrill::core::hierarchy {

// Refine (§2.1): leaf `slot` (node idx of root r, same-level neighbours refs) gets 8 children,
// whose visible bits follow the Refine rule.
void refine(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
            const std::array<NbRef, 4>& refs);

// refine with the Refine rule as it was before session 13 (every child face looked up one by
// one): the tests' reference for refine's table.
void refineReference(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                     const std::array<NbRef, 4>& refs);

// Erase (§2.1) of a live leaf: it is marked erased and the Erase rule updates its neighbours.
void eraseLeaf(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
               const std::array<NbRef, 4>& refs);

// The faces of a live leaf (state, depth) whose Erase rule can change anything: all 4, except
// at d_max, where a visible face has only erased material (or the mesh boundary) across it.
std::uint32_t eraseRuleFaces(std::uint32_t state, int depth, int dMax);
// eraseLeaf with the Erase rule on the faces of `faces` only (kVisMask: the general rule, the
// tests' reference for the skip).
void eraseLeafFaces(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                    int depth, const std::array<NbRef, 4>& refs, std::uint32_t faces);

// eraseLeafFaces with the neighbour walks as they were before session 13 (resolvePath from the
// neighbour's root, its depth from the index): the tests' reference.
void eraseLeafFacesReference(HierarchyState& h, std::uint32_t r, std::uint64_t slot,
                             std::uint64_t idx, int depth, const std::array<NbRef, 4>& refs,
                             std::uint32_t faces);

// The paths to a node's same-level neighbours across its 4 faces, walked on first use
// (walkPathFrom<true>; reached < 0: not yet), for the erasures of its children by
// eraseLimitChild. Valid while no node on them changes between internal and leaf: within one
// visit of a node whose children are at d_max, whose erasures change only those children.
struct ParentNeighbourPaths {
  std::array<int, 4> reached{-1, -1, -1, -1};
  // Room for one more step: eraseLimitChild writes the child's neighbour at [depth].
  std::array<std::array<std::uint64_t, kMaxDepth + 1>, 4> slots;  // NOLINT: written when reached
  // For the children of another node.
  void reset() { reached = {-1, -1, -1, -1}; }
};

// eraseLeaf of the live leaf child c (in `slot`, node idx at `depth` >= d_max) of a node whose
// same-level neighbours are parentRefs: the same changes, without building the child's refs, and
// with each neighbour path walked once per parent face (paths) instead of once per face.
void eraseLimitChild(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                     int depth, const std::array<NbRef, 4>& parentRefs, int c,
                     ParentNeighbourPaths& paths);

// Erase of an internal node: every live leaf below it at once (the blocks are freed and the node
// becomes one erased leaf), then the Erase rule on its 4 faces.
void eraseSubtree(HierarchyState& h, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                  int depth, const std::array<NbRef, 4>& refs);

}  // namespace tetdrill::core::hierarchy
