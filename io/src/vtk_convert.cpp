// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/io/vtk_convert.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkPoints.h>
#include <vtkTriangleFilter.h>
#include <vtkTypeUInt32Array.h>
#include <vtkTypeUInt64Array.h>
#include <vtkUnsignedCharArray.h>

#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::io {
namespace {

vtkSmartPointer<vtkPoints> makePoints(const std::vector<double>& xyz) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  const vtkIdType n = static_cast<vtkIdType>(xyz.size() / 3);
  points->SetNumberOfPoints(n);
  for (vtkIdType i = 0; i < n; ++i) {
    points->SetPoint(i, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }
  return points;
}

template <typename ArrayT, typename T>
void addCellArray(vtkDataSet* ds, const char* name, const std::vector<T>& values) {
  if (values.empty()) return;
  auto array = vtkSmartPointer<ArrayT>::New();
  array->SetName(name);
  array->SetNumberOfComponents(1);
  array->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    array->SetValue(static_cast<vtkIdType>(i), values[i]);
  }
  ds->GetCellData()->AddArray(array);
}

template <std::size_t N>
vtkSmartPointer<vtkCellArray> makeCells(const std::vector<std::array<std::uint32_t, N>>& cells) {
  auto array = vtkSmartPointer<vtkCellArray>::New();
  array->AllocateExact(static_cast<vtkIdType>(cells.size()),
                       static_cast<vtkIdType>(cells.size() * N));
  vtkIdType ids[N];
  for (const auto& c : cells) {
    for (std::size_t k = 0; k < N; ++k) ids[k] = c[k];
    array->InsertNextCell(static_cast<vtkIdType>(N), ids);
  }
  return array;
}

vtkSmartPointer<vtkUnstructuredGrid> makeGrid(
    const std::vector<double>& points, const std::vector<std::array<std::uint32_t, 4>>& tets) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(makePoints(points));
  grid->SetCells(VTK_TETRA, makeCells(tets));
  return grid;
}

}  // namespace

vtkSmartPointer<vtkPolyData> toPolyData(const core::SurfaceMesh& surface) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(makePoints(surface.points));
  poly->SetPolys(makeCells(surface.triangles));
  if (surface.rootId.size() == surface.triangles.size()) {
    addCellArray<vtkTypeUInt32Array>(poly, "root_id", surface.rootId);
  }
  return poly;
}

vtkSmartPointer<vtkUnstructuredGrid> toUnstructuredGrid(const core::SubTetMesh& mesh) {
  auto grid = makeGrid(mesh.points, mesh.tets);
  const std::size_t n = mesh.tets.size();
  if (mesh.rootId.size() == n) addCellArray<vtkTypeUInt32Array>(grid, "root_id", mesh.rootId);
  if (mesh.depth.size() == n) addCellArray<vtkUnsignedCharArray>(grid, "depth", mesh.depth);
  if (mesh.nodeIndex.size() == n) {
    addCellArray<vtkTypeUInt64Array>(grid, "node_index", mesh.nodeIndex);
  }
  if (mesh.density.size() == n) addCellArray<vtkFloatArray>(grid, "density", mesh.density);
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> toUnstructuredGrid(const core::TetMesh& mesh) {
  auto grid = makeGrid(mesh.points, mesh.tets);
  const std::size_t n = mesh.tets.size();
  if (mesh.density.size() == n) addCellArray<vtkFloatArray>(grid, "density", mesh.density);
  if (mesh.material.size() == n) addCellArray<vtkIntArray>(grid, "material", mesh.material);
  return grid;
}

core::TetMesh fromUnstructuredGrid(vtkUnstructuredGrid* grid, const char* what) {
  if (grid == nullptr || grid->GetNumberOfCells() == 0 || grid->GetNumberOfPoints() == 0) {
    throw InputError(std::string(what) + ": no tetrahedra (empty grid)");
  }
  core::TetMesh mesh;
  const vtkIdType np = grid->GetNumberOfPoints();
  mesh.points.resize(static_cast<std::size_t>(np) * 3);
  for (vtkIdType i = 0; i < np; ++i) {
    grid->GetPoint(i, &mesh.points[static_cast<std::size_t>(3 * i)]);
  }
  const vtkIdType nc = grid->GetNumberOfCells();
  mesh.tets.resize(static_cast<std::size_t>(nc));
  auto ids = vtkSmartPointer<vtkIdList>::New();
  for (vtkIdType c = 0; c < nc; ++c) {
    const int type = grid->GetCellType(c);
    if (type != VTK_TETRA) {
      throw InputError(std::string(what) + ": cell " + std::to_string(c) + " has VTK cell type " +
                       std::to_string(type) +
                       ", only linear tetrahedra (VTK_TETRA = 10) are supported");
    }
    grid->GetCellPoints(c, ids);
    for (int k = 0; k < 4; ++k) {
      const vtkIdType id = ids->GetId(k);
      if (id < 0 || id >= np) {
        throw InputError(std::string(what) + ": cell " + std::to_string(c) +
                         " refers to a point out of range");
      }
      mesh.tets[static_cast<std::size_t>(c)][static_cast<std::size_t>(k)] =
          static_cast<std::uint32_t>(id);
    }
  }
  if (vtkDataArray* d = grid->GetCellData()->GetArray("density");
      d != nullptr && d->GetNumberOfTuples() == nc) {
    mesh.density.resize(static_cast<std::size_t>(nc));
    for (vtkIdType c = 0; c < nc; ++c) {
      mesh.density[static_cast<std::size_t>(c)] = static_cast<float>(d->GetComponent(c, 0));
    }
  }
  if (vtkDataArray* m = grid->GetCellData()->GetArray("material");
      m != nullptr && m->GetNumberOfTuples() == nc) {
    mesh.material.resize(static_cast<std::size_t>(nc));
    for (vtkIdType c = 0; c < nc; ++c) {
      mesh.material[static_cast<std::size_t>(c)] = static_cast<std::int32_t>(m->GetComponent(c, 0));
    }
  }
  return mesh;
}

core::SurfaceMesh fromPolyData(vtkPolyData* poly, const char* what) {
  if (poly == nullptr || poly->GetNumberOfPoints() == 0) {
    throw InputError(std::string(what) + ": empty surface");
  }
  vtkSmartPointer<vtkPolyData> input = poly;
  if (poly->GetNumberOfStrips() > 0) {
    auto tri = vtkSmartPointer<vtkTriangleFilter>::New();
    tri->SetInputData(poly);
    tri->PassLinesOff();
    tri->PassVertsOff();
    tri->Update();
    input = tri->GetOutput();
  }
  core::SurfaceMesh surface;
  const vtkIdType np = input->GetNumberOfPoints();
  surface.points.resize(static_cast<std::size_t>(np) * 3);
  for (vtkIdType i = 0; i < np; ++i) {
    input->GetPoint(i, &surface.points[static_cast<std::size_t>(3 * i)]);
  }
  vtkCellArray* polys = input->GetPolys();
  surface.triangles.reserve(static_cast<std::size_t>(polys->GetNumberOfCells()));
  auto ids = vtkSmartPointer<vtkIdList>::New();
  polys->InitTraversal();
  vtkIdType index = 0;
  while (polys->GetNextCell(ids) != 0) {
    if (ids->GetNumberOfIds() != 3) {
      throw InputError(std::string(what) + ": polygon " + std::to_string(index) + " has " +
                       std::to_string(ids->GetNumberOfIds()) + " vertices, expected triangles");
    }
    surface.triangles.push_back({static_cast<std::uint32_t>(ids->GetId(0)),
                                 static_cast<std::uint32_t>(ids->GetId(1)),
                                 static_cast<std::uint32_t>(ids->GetId(2))});
    ++index;
  }
  if (surface.triangles.empty()) throw InputError(std::string(what) + ": no triangles");
  return surface;
}

}  // namespace tetdrill::io
