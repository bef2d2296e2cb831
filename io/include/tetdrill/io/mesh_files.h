// SPDX-License-Identifier: AGPL-3.0-or-later
// Reading and writing meshes (VTK XML and legacy, STL). Every writer is atomic (temp file +
// rename).
#pragma once
#include <filesystem>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::io {

/// Reads a tetrahedral mesh (.vtu in any encoding VTK writes, or legacy .vtk unstructured grid).
/// Cell data `density` (HU) and `material` are read when present. Non-tetra cells -> InputError.
/// The result is validated and positively oriented (core::validateAndOrient).
core::TetMesh readTetMesh(const std::filesystem::path& file);

/// Writes the root mesh as VTU (tetra cells, cell data `density`, `material`).
void writeTetMeshVtu(const core::TetMesh& mesh, const std::filesystem::path& file);

/// Writes remaining sub-tets as VTU: tetra cells, cell data root_id, depth, node_index, density.
void writeSubTetsVtu(const core::SubTetMesh& mesh, const std::filesystem::path& file);

/// Writes a surface: .vtp (cell data root_id) or .stl (binary), chosen by the extension.
void writeSurface(const core::SurfaceMesh& surface, const std::filesystem::path& file);

/// Reads a closed triangle surface: .off, .stl (ASCII or binary), .vtp, .obj (by the extension).
/// Points are merged where a format duplicates them (STL). Anything else -> InputError.
core::SurfaceMesh readSurface(const std::filesystem::path& file);

}  // namespace tetdrill::io
