// SPDX-License-Identifier: AGPL-3.0-or-later
// The one place where core types become VTK data sets and back. Everything else in TetDrill that
// needs VTK (writers, the renderer, the GUI) goes through these functions, so the core stays free
// of VTK. Points are stored as double precision (mm); no data is shared with the input.
#pragma once
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::io {

/// Triangles of a surface as vtkPolyData; cell data `root_id` (UInt32) when surface.rootId is
/// filled (one value per triangle).
vtkSmartPointer<vtkPolyData> toPolyData(const core::SurfaceMesh& surface);

/// Remaining sub-tets as tetra cells with cell data root_id (UInt32), depth (UInt8),
/// node_index (UInt64) and density (Float32), each written when its side array is filled.
vtkSmartPointer<vtkUnstructuredGrid> toUnstructuredGrid(const core::SubTetMesh& mesh);

/// Root mesh as tetra cells with cell data `density` (Float32) and `material` (Int32) when filled.
vtkSmartPointer<vtkUnstructuredGrid> toUnstructuredGrid(const core::TetMesh& mesh);

/// Tetra cells of a grid as a TetMesh (cell data `density` and `material` copied when present).
/// Throws InputError (naming `what`) on any non-tetra cell or on an empty grid. The result is NOT
/// validated: call core::validateAndOrient.
core::TetMesh fromUnstructuredGrid(vtkUnstructuredGrid* grid, const char* what = "grid");

/// Triangles of a poly data set as a SurfaceMesh (rootId left empty). Polys that are not
/// triangles, lines and vertices -> InputError naming `what`. Triangle strips are split.
core::SurfaceMesh fromPolyData(vtkPolyData* poly, const char* what = "surface");

}  // namespace tetdrill::io
