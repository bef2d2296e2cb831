// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: the carve walk behind HierarchicalMesh::carve (carve.h).
#pragma once
#include "hierarchy_state.h"
#include "tetdrill/core/carve.h"

namespace tetdrill::core::hierarchy {

// Refines every root where the field's sign may change down to its carve depth (capped at
// params.maxDepth and h.params.dMax) and Erases the empty nodes. Throws InputError for a depth
// out of range 0..kMaxDepth.
CarveResult carve(HierarchyState& h, const CarveField& field, const CarveParams& params);

}  // namespace tetdrill::core::hierarchy
