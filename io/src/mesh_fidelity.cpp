// SPDX-License-Identifier: AGPL-3.0-or-later
// Two-way surface distances with VTK (flying edges, connectivity, static cell locator).
#include "tetdrill/io/mesh_fidelity.h"

#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkGenericCell.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataConnectivityFilter.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "tetdrill/core/error.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/vtk_convert.h"

namespace tetdrill::io {
namespace {

vtkSmartPointer<vtkPolyData> isoSurface(const CtVolume& ct, double thresholdHu) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(int(ct.size[0]), int(ct.size[1]), int(ct.size[2]));
  auto scalars = vtkSmartPointer<vtkFloatArray>::New();
  scalars->SetNumberOfTuples(static_cast<vtkIdType>(ct.hu.size()));
  std::copy(ct.hu.begin(), ct.hu.end(), scalars->GetPointer(0));
  image->GetPointData()->SetScalars(scalars);
  auto contour = vtkSmartPointer<vtkFlyingEdges3D>::New();
  contour->SetInputData(image);
  contour->SetValue(0, thresholdHu);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  auto largest = vtkSmartPointer<vtkPolyDataConnectivityFilter>::New();
  largest->SetInputConnection(contour->GetOutputPort());
  largest->SetExtractionModeToLargestRegion();
  largest->Update();
  vtkSmartPointer<vtkPolyData> poly = largest->GetOutput();
  // Index space (spacing 1) -> patient frame.
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(poly->GetNumberOfPoints());
  for (vtkIdType v = 0; v < poly->GetNumberOfPoints(); ++v) {
    double q[3];
    poly->GetPoint(v, q);
    const core::Vec3 p = ct.toPhysical({q[0], q[1], q[2]});
    points->SetPoint(v, p[0], p[1], p[2]);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(points);
  out->SetPolys(poly->GetPolys());
  return out;
}

DistanceStats distances(vtkPolyData* from, vtkPolyData* to, double voxel,
                        const std::function<bool(const double*)>& use) {
  auto locator = vtkSmartPointer<vtkStaticCellLocator>::New();
  locator->SetDataSet(to);
  locator->BuildLocator();
  auto cell = vtkSmartPointer<vtkGenericCell>::New();
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(from->GetNumberOfPoints()));
  DistanceStats s;
  // Only vertices used by a triangle (the connectivity filter keeps all input points).
  std::vector<char> used(static_cast<std::size_t>(from->GetNumberOfPoints()), 0);
  const vtkIdType* ids = nullptr;
  vtkIdType n = 0;
  auto polys = from->GetPolys();
  polys->InitTraversal();
  while (polys->GetNextCell(n, ids) != 0) {
    for (vtkIdType k = 0; k < n; ++k) used[static_cast<std::size_t>(ids[k])] = 1;
  }
  for (vtkIdType v = 0; v < from->GetNumberOfPoints(); ++v) {
    if (used[static_cast<std::size_t>(v)] == 0) continue;
    double x[3], closest[3], dist2 = 0.0;
    from->GetPoint(v, x);
    if (!use(x)) continue;
    vtkIdType cellId = -1;
    int subId = 0;
    locator->FindClosestPoint(x, closest, cell, cellId, subId, dist2);
    const double dist = std::sqrt(dist2);
    if (dist > s.max) {
      s.max = dist;
      s.maxAt = {x[0], x[1], x[2]};
    }
    d.push_back(dist);
  }
  s.samples = d.size();
  if (d.empty()) return s;
  double sum = 0.0;
  std::size_t beyond = 0;
  for (double x : d) {
    sum += x;
    beyond += x > voxel ? 1 : 0;
  }
  s.mean = sum / double(d.size());
  s.fractionBeyondVoxel = double(beyond) / double(d.size());
  const auto k = static_cast<std::size_t>(std::floor(0.95 * double(d.size() - 1)));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  s.p95 = d[k];
  return s;
}

}  // namespace

FidelityReport measureFidelity(const CtVolume& ct, double thresholdHu, const core::TetMesh& mesh,
                               double voxelVolumeMm3) {
  if (mesh.numTets() == 0) throw InputError("fidelity: the mesh has no tets");
  return measureFidelity(ct, thresholdHu, boundarySurface(mesh), core::totalVolume(mesh),
                         voxelVolumeMm3);
}

FidelityReport measureFidelity(const CtVolume& ct, double thresholdHu,
                               const core::SurfaceMesh& surface, double meshVolumeMm3,
                               double voxelVolumeMm3) {
  if (surface.triangles.empty()) throw InputError("fidelity: the mesh has no boundary");
  if (ct.hu.size() != ct.numVoxels() || ct.numVoxels() == 0) {
    throw InputError("fidelity: the CT is empty");
  }
  FidelityReport r;
  r.meanSpacingMm = (ct.spacing[0] + ct.spacing[1] + ct.spacing[2]) / 3.0;
  const vtkSmartPointer<vtkPolyData> iso = isoSurface(ct, thresholdHu);
  r.isoTriangles = static_cast<std::size_t>(iso->GetNumberOfPolys());
  if (r.isoTriangles == 0) throw InputError("fidelity: the CT has no surface at the threshold");
  const vtkSmartPointer<vtkPolyData> boundary = toPolyData(surface);
  r.isoToMesh = distances(iso, boundary, r.meanSpacingMm, [](const double*) { return true; });
  r.meshToIso = distances(boundary, iso, r.meanSpacingMm, [&ct](const double* x) {
    const core::Vec3 q = ct.toIndex({x[0], x[1], x[2]});
    for (int a = 0; a < 3; ++a) {
      if (q[a] < -1e-3 || q[a] > double(ct.size[a] - 1) + 1e-3) return false;
    }
    return true;
  });
  r.meshVolumeMm3 = meshVolumeMm3;
  r.voxelVolumeMm3 = voxelVolumeMm3;
  r.volumeRatio = voxelVolumeMm3 > 0 ? r.meshVolumeMm3 / voxelVolumeMm3 : 0.0;
  return r;
}

}  // namespace tetdrill::io
