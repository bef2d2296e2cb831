// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: connected components of the remaining material (HierarchicalMesh::fragments).
#pragma once
#include "hierarchy_state.h"

namespace tetdrill::core::hierarchy {

// Volumes of the components, largest first; components below minVolume mm^3 (when > 0) are
// erased and left out, and what that changed goes to *removed (when not null).
FragmentReport fragments(HierarchyState& h, double minVolume, StepResult* removed);

}  // namespace tetdrill::core::hierarchy
