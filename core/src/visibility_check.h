// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: a from-scratch check of the visible bits (paper §2.1) against the node
// states, for a session read from a file (HierarchicalMesh::load). The erosion keeps the bits
// exact by the Refine and Erase rules and later steps rely on that (visibility.cpp skips the
// Erase rule on faces already visible at d_max), so a session whose bits do not follow from its
// tree is rejected rather than drilled or rendered wrongly.
#pragma once
#include <string>

#include "hierarchy_state.h"

namespace tetdrill::core::hierarchy {

// Whether every live leaf's visible bits are what its node states say (face f visible iff the
// region across it is not covered by live leaves, or f is on the mesh boundary), and every
// internal node without the kMayShow hint holds no leaf with a visible face. On false, `why`
// (when given) names the first root and face that disagree.
bool visibleBitsConsistent(const HierarchyState& h, std::string* why = nullptr);

}  // namespace tetdrill::core::hierarchy
