// SPDX-License-Identifier: AGPL-3.0-or-later
// Two drilled VTUs of one original mesh compared (cavity_compare.h). Steps:
//  1. read each VTU and check that every sub-tet is the node of its root that its node_index
//     names (exact barycentric lattice of the 1:8 subdivision, core/subdivision_scheme.h);
//  2. removed volumes exactly: the original's volume minus the sub-tets' (a depth-d node has
//     1/8^d of its root's volume);
//  3. each cavity as tets: the nodes that hold no remaining sub-tet below a node that does;
//     over the box of the roots either run touched, a voxel centre is in a cavity when it lies
//     in one of those (vtkStaticCellLocator);
//  4. each cavity's voxel surface (vtkFlyingEdges3D at 0.5) and the distance of every point of
//     one surface to the other (vtkCellLocator::FindClosestPoint).
#include "tetdrill/io/cavity_compare.h"

#include <vtkCellData.h>
#include <vtkCellLocator.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkStaticCellLocator.h>
#include <vtkTypeUInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/io/vtk_convert.h"
#include "vtk_errors.h"

namespace tetdrill::io {

namespace {

namespace fs = std::filesystem;
using core::Vec3;

// The remaining sub-tets of one drilled VTU.
struct Drilled {
  std::string name;
  vtkSmartPointer<vtkUnstructuredGrid> grid;
  std::vector<double> removedFraction;  // per root: 1 - remaining fraction
  double removedMm3 = 0.0;
  std::set<std::pair<std::uint32_t, std::uint64_t>> leaves;  // (root, node index) remaining
  vtkSmartPointer<vtkUnstructuredGrid> removed;              // the cavity's nodes as tets
};

vtkSmartPointer<vtkUnstructuredGrid> readVtu(const fs::path& file) {
  const std::string what = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(what + ": not found");
  if (core::lowerExtension(file) != ".vtu") {
    throw InputError(what + ": not a .vtu file (compare reads the -o output of tetdrill drill)");
  }
  auto catcher = vtkSmartPointer<detail::VtkErrorCatcher>::New();
  auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  catcher->watch(reader);
  reader->SetFileName(file.c_str());
  if (reader->CanReadFile(file.c_str()) == 0) {
    throw InputError(what + ": not a VTK XML unstructured grid file");
  }
  reader->Update();
  if (catcher->failed() || reader->GetErrorCode() != 0) {
    throw InputError(what + ": cannot read (" +
                     (catcher->failed() ? catcher->message() : std::string("corrupt file")) + ")");
  }
  vtkSmartPointer<vtkUnstructuredGrid> grid = reader->GetOutput();
  return grid;
}

std::array<core::scheme::Lattice, 4> latticeOf(std::uint64_t index) {
  std::vector<int> digits;
  for (std::uint64_t i = index; i > 0; i = core::scheme::parentIndex(i)) {
    digits.push_back(core::scheme::childNumber(i));
  }
  std::array<core::scheme::Lattice, 4> lat = core::scheme::rootLattice();
  for (auto it = digits.rbegin(); it != digits.rend(); ++it) {
    lat = core::scheme::childLattice(lat, *it);
  }
  return lat;
}

double rootVolume(const core::TetMesh& m, std::size_t r) {
  const auto& t = m.tets[r];
  return std::abs(core::signedVolume(m.point(t[0]), m.point(t[1]), m.point(t[2]), m.point(t[3])));
}

// Reads a drilled VTU and checks it against the original, sub-tet by sub-tet.
Drilled readDrilled(const core::TetMesh& original, const std::string& originalName,
                    const fs::path& file) {
  Drilled d;
  d.name = file.string();
  d.grid = readVtu(file);
  vtkCellData* cd = d.grid->GetCellData();
  vtkDataArray* rootArr = cd->GetArray("root_id");
  vtkDataArray* indexArr = cd->GetArray("node_index");
  vtkDataArray* depthArr = cd->GetArray("depth");
  const vtkIdType nc = d.grid->GetNumberOfCells();
  if (nc > 0 && (rootArr == nullptr || indexArr == nullptr || depthArr == nullptr)) {
    throw InputError(d.name +
                     ": not a drilled VTU (no cell data root_id, node_index and depth; give the "
                     "-o output of tetdrill drill)");
  }
  double extent = 1.0;
  for (double x : original.points) extent = std::max(extent, std::abs(x));
  const double tol = 1e-6 * extent;
  const std::size_t nRoots = original.tets.size();
  std::vector<double> remaining(nRoots, 0.0);
  std::set<std::pair<std::uint32_t, std::uint64_t>>& seen = d.leaves;
  auto ids = vtkSmartPointer<vtkIdList>::New();
  for (vtkIdType c = 0; c < nc; ++c) {
    const auto mismatch = [&](const std::string& why) {
      return InputError(d.name + ": sub-tet " + std::to_string(c) + " " + why + " of " +
                        originalName + " (drilled from a different original mesh?)");
    };
    if (d.grid->GetCellType(c) != VTK_TETRA) throw mismatch("is not a tetrahedron");
    const double rv = rootArr->GetTuple1(c);
    const double dv = depthArr->GetTuple1(c);
    if (!(rv >= 0) || rv >= static_cast<double>(nRoots) || rv != std::floor(rv)) {
      throw mismatch("names root " + std::to_string(static_cast<long long>(rv)) +
                     ", not one of the " + std::to_string(nRoots) + " root tets");
    }
    const auto root = static_cast<std::uint32_t>(rv);
    // 64-bit node indices: read the typed value, not a double tuple.
    auto* index64 = vtkTypeUInt64Array::SafeDownCast(indexArr);
    const std::uint64_t index = index64 != nullptr
                                    ? static_cast<std::uint64_t>(index64->GetValue(c))
                                    : static_cast<std::uint64_t>(indexArr->GetTuple1(c));
    const int depth = static_cast<int>(dv);
    if (dv != depth || depth < 0 || depth > core::scheme::kMaxDepth ||
        core::scheme::depthOf(index) != depth) {
      throw mismatch("has an inconsistent node_index/depth");
    }
    if (!seen.insert({root, index}).second) throw mismatch("appears twice");
    const auto lat = latticeOf(index);
    const auto& t = original.tets[root];
    d.grid->GetCellPoints(c, ids);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      double p[3];
      d.grid->GetPoint(ids->GetId(k), p);
      bool found = false;
      for (int q = 0; q < 4 && !found; ++q) {
        Vec3 e{0, 0, 0};
        for (int j = 0; j < 4; ++j) {
          const double w = static_cast<double>(lat[q][j]) / core::scheme::kLatticeOne;
          for (int a = 0; a < 3; ++a) e[a] += w * original.points[3 * std::size_t{t[j]} + a];
        }
        found = std::abs(e[0] - p[0]) <= tol && std::abs(e[1] - p[1]) <= tol &&
                std::abs(e[2] - p[2]) <= tol;
      }
      if (!found) throw mismatch("is not where root " + std::to_string(root) + " puts it");
    }
    remaining[root] += std::ldexp(1.0, -3 * depth);
  }
  d.removedFraction.resize(nRoots);
  for (std::size_t r = 0; r < nRoots; ++r) {
    if (remaining[r] > 1.0 + 1e-9)
      throw InputError(d.name + ": overlapping sub-tets in root " + std::to_string(r));
    d.removedFraction[r] = std::max(0.0, 1.0 - remaining[r]);
    d.removedMm3 += d.removedFraction[r] * rootVolume(original, r);
  }
  return d;
}

// The removed region of a drilled run as tets: the nodes of the touched roots that hold no
// remaining sub-tet and whose parent does (the complement of the remaining leaves in each
// hierarchy), at the positions the original gives them.
void buildRemoved(const core::TetMesh& original, Drilled& d) {
  std::set<std::pair<std::uint32_t, std::uint64_t>> ancestors;  // nodes above a remaining leaf
  for (const auto& [root, index] : d.leaves) {
    for (std::uint64_t i = index; i > 0;) {
      i = core::scheme::parentIndex(i);
      if (!ancestors.insert({root, i}).second) break;
    }
  }
  core::TetMesh cavity;
  std::vector<std::pair<std::uint64_t, int>> stack;
  for (std::uint32_t r = 0; r < original.tets.size(); ++r) {
    if (d.removedFraction[r] <= 0.0) continue;
    stack.assign(1, {0, 0});
    while (!stack.empty()) {
      const auto [index, depth] = stack.back();
      stack.pop_back();
      if (d.leaves.count({r, index})) continue;  // remaining material
      if (ancestors.count({r, index}) && depth < core::scheme::kMaxDepth) {
        for (int c = 0; c < 8; ++c)
          stack.push_back({core::scheme::childIndex(index, c), depth + 1});
        continue;
      }
      const auto lat = latticeOf(index);
      const auto& t = original.tets[r];
      std::array<std::uint32_t, 4> ids{};
      for (int q = 0; q < 4; ++q) {
        ids[q] = static_cast<std::uint32_t>(cavity.points.size() / 3);
        for (int a = 0; a < 3; ++a) {
          double x = 0.0;
          for (int j = 0; j < 4; ++j) {
            x += static_cast<double>(lat[q][j]) / core::scheme::kLatticeOne *
                 original.points[3 * std::size_t{t[j]} + a];
          }
          cavity.points.push_back(x);
        }
      }
      cavity.tets.push_back(ids);
    }
  }
  d.removed = toUnstructuredGrid(cavity);
}

vtkSmartPointer<vtkPolyData> voxelSurface(const std::vector<std::uint8_t>& mask,
                                          const std::array<std::size_t, 3>& n, const Vec3& origin,
                                          double h) {
  // One voxel of padding on every side so that the surface is closed.
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(static_cast<int>(n[0] + 2), static_cast<int>(n[1] + 2),
                       static_cast<int>(n[2] + 2));
  image->SetSpacing(h, h, h);
  image->SetOrigin(origin[0] - h, origin[1] - h, origin[2] - h);
  auto scalars = vtkSmartPointer<vtkUnsignedCharArray>::New();
  scalars->SetNumberOfTuples(static_cast<vtkIdType>((n[0] + 2) * (n[1] + 2) * (n[2] + 2)));
  scalars->Fill(0);
  for (std::size_t k = 0; k < n[2]; ++k)
    for (std::size_t j = 0; j < n[1]; ++j)
      for (std::size_t i = 0; i < n[0]; ++i) {
        if (!mask[i + n[0] * (j + n[1] * k)]) continue;
        const auto at =
            static_cast<vtkIdType>((i + 1) + (n[0] + 2) * ((j + 1) + (n[1] + 2) * (k + 1)));
        scalars->SetValue(at, 1);
      }
  image->GetPointData()->SetScalars(scalars);
  auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
  fe->SetInputData(image);
  fe->SetValue(0, 0.5);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->Update();
  vtkSmartPointer<vtkPolyData> out = fe->GetOutput();
  return out;
}

// Distance of every point of `from` to the surface `to`, stored as point data "distance_mm".
std::vector<double> surfaceDistances(vtkPolyData* from, vtkPolyData* to) {
  auto locator = vtkSmartPointer<vtkCellLocator>::New();
  locator->SetDataSet(to);
  locator->BuildLocator();
  const vtkIdType np = from->GetNumberOfPoints();
  std::vector<double> d(static_cast<std::size_t>(np));
  auto arr = vtkSmartPointer<vtkDoubleArray>::New();
  arr->SetName("distance_mm");
  arr->SetNumberOfTuples(np);
  for (vtkIdType i = 0; i < np; ++i) {
    double p[3], closest[3], dist2 = 0.0;
    vtkIdType cell = 0;
    int sub = 0;
    from->GetPoint(i, p);
    locator->FindClosestPoint(p, closest, cell, sub, dist2);
    d[static_cast<std::size_t>(i)] = std::sqrt(dist2);
    arr->SetValue(i, d[static_cast<std::size_t>(i)]);
  }
  from->GetPointData()->AddArray(arr);
  from->GetPointData()->SetActiveScalars("distance_mm");
  return d;
}

}  // namespace

CavityComparison compareCavities(const core::TetMesh& original, const std::string& originalName,
                                 const fs::path& a, const fs::path& b,
                                 const CavityCompareParams& params) {
  if (!(params.voxelMm >= 0) || !std::isfinite(params.voxelMm)) {
    throw InputError("voxel size: must be a finite number >= 0 mm");
  }
  Drilled da = readDrilled(original, originalName, a);
  Drilled db = readDrilled(original, originalName, b);
  for (Drilled* d : {&da, &db}) {
    if (d->removedMm3 <= 1e-12) {
      throw InputError(d->name + ": empty cavity (nothing was removed from " + originalName + ")");
    }
    buildRemoved(original, *d);
  }
  CavityComparison out;
  out.volumeAMm3 = da.removedMm3;
  out.volumeBMm3 = db.removedMm3;
  out.volumeDifferenceMm3 = db.removedMm3 - da.removedMm3;
  out.volumeDifferencePercent = 100.0 * out.volumeDifferenceMm3 / da.removedMm3;

  // The box of the roots either run touched.
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t r = 0; r < original.tets.size(); ++r) {
    if (da.removedFraction[r] <= 1e-12 && db.removedFraction[r] <= 1e-12) continue;
    for (std::uint32_t v : original.tets[r]) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], original.points[3 * std::size_t{v} + k]);
        hi[k] = std::max(hi[k], original.points[3 * std::size_t{v} + k]);
      }
    }
  }
  const double boxVolume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
  double h = params.voxelMm > 0 ? params.voxelMm : std::cbrt(boxVolume / 1e6);
  h = std::max(h, 1e-3);
  std::size_t total = 1;
  for (int k = 0; k < 3; ++k) {
    out.gridSize[k] = static_cast<std::size_t>(std::ceil((hi[k] - lo[k]) / h)) + 1;
    total *= out.gridSize[k];
  }
  if (total > 64'000'000) {
    throw InputError("voxel size: " + std::to_string(h) + " mm gives " + std::to_string(total) +
                     " voxels over the cavities (at most 64 million)");
  }
  out.voxelMm = h;
  // Voxel centres off the mesh's dyadic planes, so that none lies on a sub-tet face.
  const Vec3 origin{lo[0] - 0.5 * h + 0.0123457 * h, lo[1] - 0.5 * h + 0.0234561 * h,
                    lo[2] - 0.5 * h + 0.0345679 * h};

  // A voxel centre is in a cavity when it lies in one of its removed nodes (not "in the
  // original but in no remaining sub-tet": VTK's inside test has a tolerance relative to the
  // cell, which would put centres just outside the bone into the cavity where it was cut).
  const auto locatorOf = [](vtkUnstructuredGrid* g) {
    auto loc = vtkSmartPointer<vtkStaticCellLocator>::New();
    loc->SetDataSet(g);
    loc->BuildLocator();
    return loc;
  };
  const auto inA = locatorOf(da.removed), inB = locatorOf(db.removed);
  const auto& n = out.gridSize;
  std::vector<std::uint8_t> maskA(total, 0), maskB(total, 0);
  for (std::size_t k = 0; k < n[2]; ++k)
    for (std::size_t j = 0; j < n[1]; ++j)
      for (std::size_t i = 0; i < n[0]; ++i) {
        double x[3] = {origin[0] + h * static_cast<double>(i),
                       origin[1] + h * static_cast<double>(j),
                       origin[2] + h * static_cast<double>(k)};
        const std::size_t at = i + n[0] * (j + n[1] * k);
        maskA[at] = inA->FindCell(x) >= 0;
        maskB[at] = inB->FindCell(x) >= 0;
        out.voxelsA += maskA[at];
        out.voxelsB += maskB[at];
        out.voxelsBoth += maskA[at] && maskB[at];
      }
  for (const auto& [d, count] : {std::pair{&da, out.voxelsA}, std::pair{&db, out.voxelsB}}) {
    if (count == 0) {
      throw InputError(d->name + ": the cavity holds no voxel centre (give a smaller --voxel)");
    }
  }
  out.dice =
      2.0 * static_cast<double>(out.voxelsBoth) / static_cast<double>(out.voxelsA + out.voxelsB);

  out.surfaceA = voxelSurface(maskA, n, origin, h);
  out.surfaceB = voxelSurface(maskB, n, origin, h);
  std::vector<double> dA = surfaceDistances(out.surfaceA, out.surfaceB);
  std::vector<double> dB = surfaceDistances(out.surfaceB, out.surfaceA);
  double sum = 0.0;
  for (double x : dA) sum += x;
  for (double x : dB) sum += x;
  out.meanSurfaceDistanceMm =
      sum / static_cast<double>(std::max<std::size_t>(1, dA.size() + dB.size()));
  std::sort(dA.begin(), dA.end());
  std::sort(dB.begin(), dB.end());
  out.hausdorff95Mm =
      std::max(core::percentileOfSorted(dA, 0.95), core::percentileOfSorted(dB, 0.95));
  out.hausdorffMaxMm = std::max(dA.empty() ? 0.0 : dA.back(), dB.empty() ? 0.0 : dB.back());
  return out;
}

}  // namespace tetdrill::io
