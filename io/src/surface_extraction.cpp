// SPDX-License-Identifier: AGPL-3.0-or-later
// Bone surface from the label map with VTK, and the closed/manifold check that runs before TetGen.
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkImageGaussianSmooth.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkQuadricDecimation.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <map>
#include <unordered_map>

#include "tetdrill/core/error.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/vtk_convert.h"
#include "vtk_errors.h"

namespace tetdrill::io {

namespace {

// Trilinear sample of a float image (x fastest) at continuous index q; 0 outside.
float trilinear(const std::vector<float>& img, const std::array<long long, 3>& n, double x,
                double y, double z) {
  if (x < 0 || y < 0 || z < 0 || x > double(n[0] - 1) || y > double(n[1] - 1) ||
      z > double(n[2] - 1)) {
    return 0.f;
  }
  const long long i = std::min<long long>(static_cast<long long>(x), n[0] - 2);
  const long long j = std::min<long long>(static_cast<long long>(y), n[1] - 2);
  const long long k = std::min<long long>(static_cast<long long>(z), n[2] - 2);
  const double u = x - double(i), v = y - double(j), w = z - double(k);
  const auto at = [&](long long a, long long b, long long c) {
    return double(img[static_cast<std::size_t>(a + n[0] * (b + n[1] * c))]);
  };
  const double c00 = at(i, j, k) * (1 - u) + at(i + 1, j, k) * u;
  const double c10 = at(i, j + 1, k) * (1 - u) + at(i + 1, j + 1, k) * u;
  const double c01 = at(i, j, k + 1) * (1 - u) + at(i + 1, j, k + 1) * u;
  const double c11 = at(i, j + 1, k + 1) * (1 - u) + at(i + 1, j + 1, k + 1) * u;
  return static_cast<float>((c00 * (1 - v) + c10 * v) * (1 - w) + (c01 * (1 - v) + c11 * v) * w);
}

}  // namespace

core::SurfaceMesh extractBoneSurface(const LabelMap& labels, const MeshingParams& params,
                                     double* gridSpacing) {
  if (params.targetTriangles < 100) throw InputError("targetTriangles: must be at least 100");
  // 1. Bounding box of the bone and its staircase surface area (to choose the grid).
  std::array<long long, 3> lo{LLONG_MAX, LLONG_MAX, LLONG_MAX}, hi{-1, -1, -1};
  double area = 0.0;
  const std::array<double, 3> faceArea{labels.spacing[1] * labels.spacing[2],
                                       labels.spacing[0] * labels.spacing[2],
                                       labels.spacing[0] * labels.spacing[1]};
  for (std::size_t k = 0; k < labels.size[2]; ++k) {
    for (std::size_t j = 0; j < labels.size[1]; ++j) {
      for (std::size_t i = 0; i < labels.size[0]; ++i) {
        if (labels.labels[labels.index(i, j, k)] == 0) continue;
        const std::array<std::size_t, 3> ijk{i, j, k};
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], static_cast<long long>(ijk[a]));
          hi[a] = std::max(hi[a], static_cast<long long>(ijk[a]));
          for (int side = -1; side <= 1; side += 2) {
            std::array<long long, 3> nb{static_cast<long long>(i), static_cast<long long>(j),
                                        static_cast<long long>(k)};
            nb[a] += side;
            const bool outside = nb[a] < 0 || nb[a] >= static_cast<long long>(labels.size[a]);
            if (outside || labels.labels[labels.index(std::size_t(nb[0]), std::size_t(nb[1]),
                                                      std::size_t(nb[2]))] == 0) {
              area += faceArea[a];
            }
          }
        }
      }
    }
  }
  if (hi[0] < 0) throw InputError("surface extraction: the label map is empty");
  // A staircase overestimates a smooth surface's area by about 1.5; flying edges makes about
  // 2.2 triangles per h^2 of surface on an isotropic grid of spacing h.
  const double smoothArea = area / 1.5;
  const double minSpacing = std::min({labels.spacing[0], labels.spacing[1], labels.spacing[2]});
  const double oversampling = std::max(1.0, params.oversampling);
  const double wanted = oversampling * params.targetTriangles;
  double h = std::max(minSpacing, std::sqrt(2.2 * smoothArea / wanted));

  // 2. Float mask of the bounding box with a margin for the blur.
  vtkSmartPointer<vtkPolyData> poly;
  for (int pass = 0; pass < 3; ++pass) {
    const double sigmaMm =
        params.blurSigma * std::max({labels.spacing[0], labels.spacing[1], labels.spacing[2]});
    std::array<long long, 3> pad{}, n{};
    for (int a = 0; a < 3; ++a) {
      pad[a] = static_cast<long long>(
                   std::ceil(3.0 * sigmaMm / labels.spacing[a] + h / labels.spacing[a])) +
               2;
      n[a] = hi[a] - lo[a] + 1 + 2 * pad[a];
    }
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(int(n[0]), int(n[1]), int(n[2]));
    auto scalars = vtkSmartPointer<vtkFloatArray>::New();
    scalars->SetNumberOfTuples(n[0] * n[1] * n[2]);
    scalars->FillValue(0.f);
    float* data = scalars->GetPointer(0);
    for (long long k = lo[2]; k <= hi[2]; ++k) {
      for (long long j = lo[1]; j <= hi[1]; ++j) {
        for (long long i = lo[0]; i <= hi[0]; ++i) {
          if (labels.labels[labels.index(std::size_t(i), std::size_t(j), std::size_t(k))] == 0)
            continue;
          data[(i - lo[0] + pad[0]) + n[0] * ((j - lo[1] + pad[1]) + n[1] * (k - lo[2] + pad[2]))] =
              1.f;
        }
      }
    }
    image->GetPointData()->SetScalars(scalars);
    auto blur = vtkSmartPointer<vtkImageGaussianSmooth>::New();
    blur->SetInputData(image);
    blur->SetDimensionality(3);
    blur->SetStandardDeviations(sigmaMm / labels.spacing[0], sigmaMm / labels.spacing[1],
                                sigmaMm / labels.spacing[2]);
    blur->SetRadiusFactors(3.0, 3.0, 3.0);
    blur->Update();
    vtkDataArray* blurred = blur->GetOutput()->GetPointData()->GetScalars();
    std::vector<float> field(static_cast<std::size_t>(n[0] * n[1] * n[2]));
    for (vtkIdType v = 0; v < static_cast<vtkIdType>(field.size()); ++v) {
      field[static_cast<std::size_t>(v)] = static_cast<float>(blurred->GetComponent(v, 0));
    }
    // 3. Resample onto the isotropic marching grid (local frame: spacing-scaled box indices).
    std::array<int, 3> m{};
    std::array<double, 3> extent{};
    for (int a = 0; a < 3; ++a) {
      extent[a] = double(n[a] - 1) * labels.spacing[a];
      m[a] = static_cast<int>(std::floor(extent[a] / h)) + 1;
    }
    auto grid = vtkSmartPointer<vtkImageData>::New();
    grid->SetDimensions(m[0], m[1], m[2]);
    grid->SetSpacing(h, h, h);
    auto values = vtkSmartPointer<vtkFloatArray>::New();
    values->SetNumberOfTuples(static_cast<vtkIdType>(m[0]) * m[1] * m[2]);
    float* out = values->GetPointer(0);
    for (int k = 0; k < m[2]; ++k) {
      for (int j = 0; j < m[1]; ++j) {
        for (int i = 0; i < m[0]; ++i) {
          float v = trilinear(field, n, i * h / labels.spacing[0], j * h / labels.spacing[1],
                              k * h / labels.spacing[2]);
          // Keep the grid's outer layer empty so that the level set is closed.
          if (i == 0 || j == 0 || k == 0 || i + 1 == m[0] || j + 1 == m[1] || k + 1 == m[2])
            v = 0.f;
          // Nudge values equal to the iso value: they would make zero-area triangles.
          if (v == 0.5f) v = 0.5001f;
          out[i + std::size_t(m[0]) * (j + std::size_t(m[1]) * k)] = v;
        }
      }
    }
    grid->GetPointData()->SetScalars(values);
    auto catcher = vtkSmartPointer<detail::VtkErrorCatcher>::New();
    auto contour = vtkSmartPointer<vtkFlyingEdges3D>::New();
    catcher->watch(contour);
    contour->SetInputData(grid);
    contour->SetValue(0, 0.5);
    contour->ComputeNormalsOff();
    contour->ComputeGradientsOff();
    contour->ComputeScalarsOff();
    contour->InterpolateAttributesOff();
    contour->Update();
    if (catcher->failed()) throw ProcessingError("surface extraction: " + catcher->message());
    poly = contour->GetOutput();
    const double count = double(poly->GetNumberOfPolys());
    if (count == 0) {
      throw InputError("surface extraction: the bone is thinner than the surface grid (" +
                       std::to_string(h) + " mm); raise --target-triangles");
    }
    if (count <= 1.4 * wanted || h <= minSpacing) {
      // Map local coordinates (mm from the padded box corner) to the label map's index space.
      for (vtkIdType v = 0; v < poly->GetNumberOfPoints(); ++v) {
        double p[3];
        poly->GetPoint(v, p);
        for (int a = 0; a < 3; ++a) p[a] = p[a] / labels.spacing[a] + double(lo[a] - pad[a]);
        poly->GetPoints()->SetPoint(v, p);
      }
      break;
    }
    h *= std::sqrt(count / wanted);  // estimate was off: coarser grid
    poly = nullptr;
  }
  if (poly == nullptr)
    throw ProcessingError("surface extraction: cannot reach the triangle target");
  if (gridSpacing != nullptr) *gridSpacing = h;

  if (params.smoothingIterations > 0) {
    auto smooth = vtkSmartPointer<vtkWindowedSincPolyDataFilter>::New();
    smooth->SetInputData(poly);
    smooth->SetNumberOfIterations(params.smoothingIterations);
    smooth->SetPassBand(params.smoothingPassBand);
    smooth->BoundarySmoothingOff();
    smooth->FeatureEdgeSmoothingOff();
    smooth->NonManifoldSmoothingOn();
    smooth->NormalizeCoordinatesOn();
    smooth->Update();
    poly = smooth->GetOutput();
  }
  if (oversampling > 1.0 && poly->GetNumberOfPolys() > params.targetTriangles) {
    auto decimate = vtkSmartPointer<vtkQuadricDecimation>::New();
    decimate->SetInputData(poly);
    decimate->SetTargetReduction(1.0 -
                                 double(params.targetTriangles) / double(poly->GetNumberOfPolys()));
    decimate->VolumePreservationOn();
    decimate->Update();
    poly = decimate->GetOutput();
  }
  core::SurfaceMesh surface = fromPolyData(poly, "bone surface");
  // Points are in continuous label-map indices: move them to the patient frame.
  std::vector<std::uint32_t> remap(surface.points.size() / 3, core::kNoTet);
  std::vector<double> points;
  for (auto& tri : surface.triangles) {
    for (auto& v : tri) {
      if (remap[v] == core::kNoTet) {
        remap[v] = static_cast<std::uint32_t>(points.size() / 3);
        const core::Vec3 p = labels.toPhysical(
            {surface.points[3 * v], surface.points[3 * v + 1], surface.points[3 * v + 2]});
        points.insert(points.end(), p.begin(), p.end());
      }
      v = remap[v];
    }
  }
  surface.points = std::move(points);
  // Outward orientation: the enclosed (signed) volume must be positive.
  double volume6 = 0.0;
  for (const auto& t : surface.triangles) {
    const double* a = &surface.points[3 * t[0]];
    const double* b = &surface.points[3 * t[1]];
    const double* c = &surface.points[3 * t[2]];
    volume6 += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
               a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  if (volume6 < 0) {
    for (auto& t : surface.triangles) std::swap(t[1], t[2]);
  }
  return surface;
}

std::string checkClosedManifold(const core::SurfaceMesh& surface) {
  if (surface.triangles.empty()) return "the surface has no triangles";
  // Every directed edge must occur exactly once and its reverse exactly once.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(surface.triangles.size() * 3);
  const auto key = [](std::uint32_t a, std::uint32_t b) {
    return (std::uint64_t(a) << 32) | std::uint64_t(b);
  };
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const auto& tri = surface.triangles[t];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      return "triangle " + std::to_string(t) + " is degenerate (repeated vertex)";
    }
    const double* a = &surface.points[3 * tri[0]];
    const double* b = &surface.points[3 * tri[1]];
    const double* c = &surface.points[3 * tri[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                         u[0] * w[1] - u[1] * w[0]};
    if (n[0] * n[0] + n[1] * n[1] + n[2] * n[2] == 0.0) {
      return "triangle " + std::to_string(t) + " has zero area";
    }
    for (int k = 0; k < 3; ++k) {
      if (++directed[key(tri[k], tri[(k + 1) % 3])] > 1) {
        return "edge " + std::to_string(tri[k]) + "-" + std::to_string(tri[(k + 1) % 3]) +
               " is used by more than two triangles or inconsistently oriented (non-manifold)";
      }
    }
  }
  for (const auto& [k, count] : directed) {
    (void)count;
    const auto a = static_cast<std::uint32_t>(k >> 32), b = static_cast<std::uint32_t>(k);
    if (directed.find(key(b, a)) == directed.end()) {
      return "edge " + std::to_string(a) + "-" + std::to_string(b) +
             " has only one triangle (the surface has a hole)";
    }
  }
  return {};
}

}  // namespace tetdrill::io
