// SPDX-License-Identifier: AGPL-3.0-or-later
// keptTets: a mesh's tets that a filter keeps, with their points renumbered (io-internal).
#pragma once
#include <cstdint>
#include <vector>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::io {

/// The tets t of `mesh` with keep[t] != 0 (keep has one entry per tet), in their order, with only
/// the points they use, numbered in order of first use (tet by tet, vertex slot by slot). density
/// and material follow their tets when they hold one entry per tet, and stay empty otherwise.
core::TetMesh keptTets(const core::TetMesh& mesh, const std::vector<std::uint8_t>& keep);

}  // namespace tetdrill::io
