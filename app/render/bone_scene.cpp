// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/bone_scene.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCylinderSource.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLightKit.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTransform.h>
#include <vtkTriangleFilter.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <unordered_map>

#include "tetdrill/core/error.h"
#include "tetdrill/io/vtk_convert.h"

namespace tetdrill::render {

namespace {

/// Colour of cortical bone under the OR lights (ivory), and of the steel burr.
constexpr double kBoneColor[3] = {0.90, 0.86, 0.76};
constexpr double kSteelColor[3] = {0.78, 0.79, 0.83};
constexpr double kSpinColor[3] = {0.93, 0.80, 0.45};
constexpr double kHandleColor[3] = {0.30, 0.33, 0.38};
/// Faces meeting at more than this angle keep separate normals (the cube's edges stay sharp,
/// the small facets of an eroded crater are smoothed).
constexpr double kFeatureAngleDeg = 60.0;
/// A chunk holding more triangles than this after an update is split in two (splitIfLarge).
constexpr std::size_t kMaxChunkTriangles = 1500;
/// Width of the band around a drilled capsule whose vertices take the capsule's normal: a
/// fraction of its radius plus a fixed part (about a deep sub-tet), see capsuleNormal.
constexpr double kSphereBand = 0.12;
constexpr double kSphereBandMm = 0.05;

struct PointKey {
  double x, y, z;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    // Adding +0.0 turns -0.0 into +0.0: equal keys must hash equally.
    const double c[3] = {k.x + 0.0, k.y + 0.0, k.z + 0.0};
    std::uint64_t h[3];
    std::memcpy(h, c, sizeof h);
    std::uint64_t v = h[0] * 0x9E3779B97F4A7C15ull;
    v ^= h[1] + 0x7F4A7C159E3779B9ull + (v << 6) + (v >> 2);
    v ^= h[2] + 0x94D049BB133111EBull + (v << 6) + (v >> 2);
    return static_cast<std::size_t>(v);
  }
};

}  // namespace

// Points are merged exactly first (a sub-tet vertex shared by several roots appears once per
// root in appendVisibleTriangles' output). Every triangle corner then gets the area-weighted mean
// of the normals of the triangles around its vertex that lie within kFeatureAngleDeg of its own
// triangle (so the cube's edges stay sharp), and corners are emitted unshared (3 points per
// triangle) so that no splitting bookkeeping is needed.
vtkSmartPointer<vtkPolyData> smoothedSurface(const core::SurfaceMesh& s) {
  const std::size_t nIn = s.points.size() / 3;
  std::unordered_map<PointKey, std::uint32_t, PointKeyHash> ids;
  ids.reserve(nIn);
  std::vector<std::uint32_t> remap(nIn);
  for (std::size_t i = 0; i < nIn; ++i) {
    const PointKey k{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
    remap[i] = ids.try_emplace(k, static_cast<std::uint32_t>(ids.size())).first->second;
  }
  const std::size_t nv = ids.size();
  const std::size_t nt = s.triangles.size();
  // Area-weighted face normals and their unit versions.
  std::vector<std::array<double, 3>> fn(nt), un(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = s.triangles[t];
    const double* a = &s.points[3 * tri[0]];
    const double* b = &s.points[3 * tri[1]];
    const double* c = &s.points[3 * tri[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    fn[t] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double l = std::sqrt(fn[t][0] * fn[t][0] + fn[t][1] * fn[t][1] + fn[t][2] * fn[t][2]);
    un[t] = l > 0.0 ? std::array<double, 3>{fn[t][0] / l, fn[t][1] / l, fn[t][2] / l}
                    : std::array<double, 3>{0.0, 0.0, 0.0};
  }
  // Triangles around each vertex (CSR).
  std::vector<std::uint32_t> start(nv + 1, 0), around(3 * nt);
  for (const auto& tri : s.triangles)
    for (std::uint32_t v : tri) ++start[remap[v] + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < nt; ++t)
    for (std::uint32_t v : s.triangles[t]) around[fill[remap[v]]++] = static_cast<std::uint32_t>(t);

  const double cosFeature = std::cos(kFeatureAngleDeg * M_PI / 180.0);
  core::SurfaceMesh corners;
  corners.points.resize(9 * nt);
  vtkNew<vtkFloatArray> normals;
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(static_cast<vtkIdType>(3 * nt));
  float* out = normals->GetPointer(0);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = s.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::size_t corner = 3 * t + k;
      for (int d = 0; d < 3; ++d) corners.points[3 * corner + d] = s.points[3 * tri[k] + d];
      const std::uint32_t v = remap[tri[k]];
      double n[3] = {0.0, 0.0, 0.0};
      for (std::uint32_t i = start[v]; i < start[v + 1]; ++i) {
        const std::uint32_t u = around[i];
        if (un[u][0] * un[t][0] + un[u][1] * un[t][1] + un[u][2] * un[t][2] < cosFeature) continue;
        for (int d = 0; d < 3; ++d) n[d] += fn[u][d];
      }
      double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (l <= 0.0) {
        for (int d = 0; d < 3; ++d) n[d] = un[t][d];
        l = 1.0;
      }
      for (double& x : n) x /= l;
      for (int d = 0; d < 3; ++d) out[3 * corner + d] = static_cast<float>(n[d]);
    }
  }
  // Built directly rather than through io::toPolyData: this runs on every erosion step and the
  // corner layout is trivial (points 3t, 3t+1, 3t+2 form triangle t).
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(static_cast<vtkIdType>(3 * nt));
  float* xyz = coords->GetPointer(0);
  for (std::size_t i = 0; i < 9 * nt; ++i) xyz[i] = static_cast<float>(corners.points[i]);
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  vtkNew<vtkIdTypeArray> offsets;
  vtkNew<vtkIdTypeArray> connectivity;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(nt + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(3 * nt));
  for (vtkIdType t = 0; t <= static_cast<vtkIdType>(nt); ++t) offsets->SetValue(t, 3 * t);
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(3 * nt); ++i) connectivity->SetValue(i, i);
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetPolys(polys);
  pd->GetPointData()->SetNormals(normals);
  return pd;
}

namespace {

/// Smoothed point normals with feature edges split (see kFeatureAngleDeg), for surfaces read
/// from files (orientation made consistent on request).
vtkSmartPointer<vtkPolyData> withNormals(vtkPolyData* in, bool consistent) {
  auto out = vtkSmartPointer<vtkPolyData>::New();
  if (in->GetNumberOfCells() == 0) {
    out->ShallowCopy(in);
    return out;
  }
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(in);
  normals->SetFeatureAngle(kFeatureAngleDeg);
  normals->SplittingOn();
  normals->SetConsistency(consistent);
  normals->AutoOrientNormalsOff();
  normals->ComputePointNormalsOn();
  normals->ComputeCellNormalsOff();
  normals->Update();
  out->ShallowCopy(normals->GetOutput());
  return out;
}

void styleBone(vtkActor* actor) {
  vtkProperty* p = actor->GetProperty();
  p->SetColor(kBoneColor[0], kBoneColor[1], kBoneColor[2]);
  p->SetAmbient(0.12);
  p->SetDiffuse(0.82);
  p->SetSpecular(0.18);
  p->SetSpecularPower(24.0);
  p->SetInterpolationToPhong();
}

double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

CameraPreset parseCameraPreset(std::string_view name, std::string_view option) {
  if (name == "iso") return CameraPreset::kIso;
  if (name == "front") return CameraPreset::kFront;
  if (name == "back") return CameraPreset::kBack;
  if (name == "left") return CameraPreset::kLeft;
  if (name == "right") return CameraPreset::kRight;
  if (name == "top") return CameraPreset::kTop;
  if (name == "bottom") return CameraPreset::kBottom;
  throw InputError(std::string(option) + ": unknown camera '" + std::string(name) + "' (expected " +
                   std::string(cameraPresetNames()) + ")");
}

std::string_view cameraPresetNames() { return "iso|front|back|left|right|top|bottom"; }

struct BoneScene::Impl {
  struct Chunk {
    std::vector<std::uint32_t> roots;
    vtkSmartPointer<vtkPolyDataMapper> mapper;
    vtkSmartPointer<vtkActor> actor;
    std::size_t triangles = 0;
    // The poly data the mapper shows and its arrays, reused by assemble().
    vtkSmartPointer<vtkPolyData> polyData;
    vtkSmartPointer<vtkFloatArray> coords, normals;
    vtkSmartPointer<vtkIdTypeArray> offsets, connectivity;
    vtkSmartPointer<vtkCellArray> polys;
    vtkIdType capacity = -1;  ///< triangles the arrays hold without reallocating
    vtkIdType filledIds = 0;  ///< triangles whose ids are written (identity, see assemble)
  };

  vtkNew<vtkRenderer> renderer;
  std::vector<Chunk> chunks;
  /// Capsules drilled so far and a uniform grid over them (cell -> capsule ids) for the
  /// sphere normals of the eroded surface.
  std::vector<core::Capsule> eroded;
  std::unordered_map<long long, std::vector<std::uint32_t>> erodedGrid;
  double gridCell = 0.0;
  std::vector<std::uint32_t> chunkOfRoot;
  std::vector<core::Vec3> rootCentroid;
  SurfaceUpdateInfo last;

  // Drill: burr (sphere), shaft and handle (cylinders) in a local frame where the burr centre is
  // the origin and the axis towards the handle is +y; one user transform places all three.
  vtkNew<vtkSphereSource> burrSource;
  vtkNew<vtkCylinderSource> shaftSource;
  vtkNew<vtkCylinderSource> handleSource;
  vtkNew<vtkActor> burr;
  vtkNew<vtkActor> shaft;
  vtkNew<vtkActor> handle;
  vtkNew<vtkTransform> drillTransform;
  vtkNew<vtkTransform> burrTransform;
  double drillRadius = -1.0;
  bool drillShown = false;

  Impl() {
    renderer->GradientBackgroundOn();
    renderer->SetBackground(0.06, 0.07, 0.09);
    renderer->SetBackground2(0.29, 0.32, 0.38);
    renderer->SetUseFXAA(true);
    renderer->SetTwoSidedLighting(true);
    renderer->RemoveAllLights();
    vtkNew<vtkLightKit> lights;
    lights->SetKeyLightIntensity(0.85);
    lights->AddLightsToRenderer(renderer);

    burrSource->SetThetaResolution(24);
    burrSource->SetPhiResolution(16);
    shaftSource->SetResolution(24);
    handleSource->SetResolution(32);
    vtkActor* parts[3] = {burr, shaft, handle};
    vtkAlgorithm* sources[3] = {burrSource, shaftSource, handleSource};
    for (int i = 0; i < 3; ++i) {
      vtkNew<vtkPolyDataMapper> m;
      m->SetInputConnection(sources[i]->GetOutputPort());
      parts[i]->SetMapper(m);
      parts[i]->PickableOff();
      parts[i]->VisibilityOff();
      parts[i]->GetProperty()->SetSpecular(0.7);
      parts[i]->GetProperty()->SetSpecularPower(50.0);
      parts[i]->GetProperty()->SetInterpolationToPhong();
      renderer->AddActor(parts[i]);
    }
    burr->GetProperty()->SetColor(kSteelColor[0], kSteelColor[1], kSteelColor[2]);
    shaft->GetProperty()->SetColor(kSteelColor[0], kSteelColor[1], kSteelColor[2]);
    handle->GetProperty()->SetColor(kHandleColor[0], kHandleColor[1], kHandleColor[2]);
    handle->GetProperty()->SetSpecular(0.3);
    // Pre-multiplied: the spin about the burr's own axis comes before the drill's placement.
    burrTransform->SetInput(drillTransform);
    shaft->SetUserTransform(drillTransform);
    handle->SetUserTransform(drillTransform);
    burr->SetUserTransform(burrTransform);
  }

  void removeChunks() {
    for (auto& c : chunks) renderer->RemoveActor(c.actor);
    for (auto& sp : spares) renderer->RemoveActor(sp.actor);
    spares.clear();
    chunks.clear();
    chunkOfRoot.clear();
    rootTris.clear();
  }

  Chunk& addChunk() {
    Chunk c;
    if (!spares.empty()) {
      // Made ahead by setMesh: adding an actor to a renderer with a thousand props costs a
      // linear search of its collection, too slow for a split during an erosion step.
      c.mapper = std::move(spares.back().mapper);
      c.actor = std::move(spares.back().actor);
      spares.pop_back();
      c.actor->VisibilityOn();
      c.actor->PickableOn();
    } else {
      c.mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
      c.mapper->ScalarVisibilityOff();
      c.actor = vtkSmartPointer<vtkActor>::New();
      c.actor->SetMapper(c.mapper);
      styleBone(c.actor);
      renderer->AddActor(c.actor);
    }
    chunks.push_back(std::move(c));
    return chunks.back();
  }

  /// Hidden actors kept in the renderer for chunks that splits create while drilling.
  struct Spare {
    vtkSmartPointer<vtkPolyDataMapper> mapper;
    vtkSmartPointer<vtkActor> actor;
  };
  std::vector<Spare> spares;

  void makeSpares(std::size_t count) {
    while (spares.size() < count) {
      Spare sp;
      sp.mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
      sp.mapper->ScalarVisibilityOff();
      sp.actor = vtkSmartPointer<vtkActor>::New();
      sp.actor->SetMapper(sp.mapper);
      sp.actor->VisibilityOff();
      sp.actor->PickableOff();
      styleBone(sp.actor);
      renderer->AddActor(sp.actor);
      spares.push_back(std::move(sp));
    }
  }

  // ---- per-root triangle cache ------------------------------------------------------------
  // Every root keeps its shaded triangles (3 corners x position and normal, float, as the mapper
  // takes them) tagged with their render cell. An erosion step re-extracts only the flagged
  // cells of the changed roots (StepResult::changedCells) and the chunks holding them are
  // re-assembled by copying: the per-step cost follows the changed part of the surface, not the
  // size of the roots or chunks.
  //
  // Normals are a function of each triangle alone, so no neighbourhood is needed:
  // - a triangle on the original surface (mesh boundary) interpolates the smoothed normals of
  //   its root face's corners (computed once per mesh, crease-preserving at kFeatureAngleDeg):
  //   sub-triangles of a refined face shade exactly like the unrefined face;
  // - a triangle exposed by erosion takes, per corner, the normal of the capsule that cut it
  //   (capsuleNormal), blended with its own face normal across the band.
  struct RootTris {
    std::vector<float> pos;  ///< 9 per triangle
    std::vector<float> nrm;  ///< 9 per triangle
    std::vector<std::uint8_t> cell;
    void clear() {
      pos.clear();
      nrm.clear();
      cell.clear();
    }
    /// Drops the triangles of the cells in `cells`.
    void drop(std::uint64_t cells) {
      std::size_t w = 0;
      for (std::size_t t = 0; t < cell.size(); ++t) {
        if ((cells >> cell[t]) & 1u) continue;
        if (w != t) {
          std::memcpy(&pos[9 * w], &pos[9 * t], 9 * sizeof(float));
          std::memcpy(&nrm[9 * w], &nrm[9 * t], 9 * sizeof(float));
          cell[w] = cell[t];
        }
        ++w;
      }
      pos.resize(9 * w);
      nrm.resize(9 * w);
      cell.resize(w);
    }
  };
  std::vector<RootTris> rootTris;
  std::vector<std::array<core::Vec3, 4>> rootPts;
  /// Per root face (4 r + f): index into boundaryNormals, -1 when the face has a neighbour.
  std::vector<std::int32_t> boundaryFaceOf;
  /// Per boundary face: the smoothed normal at each of the root's 4 vertex slots (the slot
  /// opposite the face unused).
  std::vector<std::array<std::array<float, 3>, 4>> boundaryNormals;

  /// Root geometry and the smoothed corner normals of the original surface.
  void prepareRoots(const core::HierarchicalMesh& mesh) {
    const core::TetMesh& m = mesh.rootMesh();
    const std::size_t n = m.numTets();
    rootTris.assign(n, RootTris{});
    rootPts.resize(n);
    for (std::size_t r = 0; r < n; ++r)
      for (int j = 0; j < 4; ++j) rootPts[r][j] = m.point(m.tets[r][j]);
    leafSize.assign(n, 0.0);
    double maxLeaf = 0.0;
    const double levels = std::ldexp(1.0, std::clamp(mesh.params().dMax, 0, 30));
    for (std::size_t r = 0; r < n; ++r) {
      double longest = 0.0;
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) {
          double d2 = 0.0;
          for (int k = 0; k < 3; ++k)
            d2 += (rootPts[r][a][k] - rootPts[r][b][k]) * (rootPts[r][a][k] - rootPts[r][b][k]);
          longest = std::max(longest, std::sqrt(d2));
        }
      leafSize[r] = longest / levels;
      maxLeaf = std::max(maxLeaf, leafSize[r]);
    }
    if (maxLeaf != maxLeafSize) {
      maxLeafSize = maxLeaf;
      if (!eroded.empty()) rebuildGrid();
    }
    const core::Adjacency& adj = mesh.adjacency();
    boundaryFaceOf.assign(4 * n, -1);
    struct Face {
      std::uint32_t root;
      int f;
      std::array<double, 3> areaNormal, unit;
    };
    std::vector<Face> faces;
    for (std::size_t r = 0; r < n; ++r) {
      for (int f = 0; f < 4; ++f) {
        if (adj.faces[r][f].tet != core::kNoTet) continue;
        // Outward: away from the vertex opposite the face (roots are positively oriented).
        int k[3], c = 0;
        for (int j = 0; j < 4; ++j)
          if (j != f) k[c++] = j;
        const core::Vec3& a = rootPts[r][k[0]];
        const core::Vec3& b = rootPts[r][k[1]];
        const core::Vec3& d = rootPts[r][k[2]];
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        std::array<double, 3> nn = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                                    u[0] * v[1] - u[1] * v[0]};
        const core::Vec3& o = rootPts[r][f];
        if (nn[0] * (o[0] - a[0]) + nn[1] * (o[1] - a[1]) + nn[2] * (o[2] - a[2]) > 0.0)
          for (double& x : nn) x = -x;
        const double l = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        std::array<double, 3> un{0.0, 0.0, 0.0};
        if (l > 0.0) un = {nn[0] / l, nn[1] / l, nn[2] / l};
        boundaryFaceOf[4 * r + f] = static_cast<std::int32_t>(faces.size());
        faces.push_back({static_cast<std::uint32_t>(r), f, nn, un});
      }
    }
    // Boundary faces around each mesh vertex (CSR).
    std::vector<std::uint32_t> start(m.numPoints() + 1, 0);
    for (const Face& fc : faces)
      for (int j = 0; j < 4; ++j)
        if (j != fc.f) ++start[m.tets[fc.root][j] + 1];
    for (std::size_t v = 0; v < m.numPoints(); ++v) start[v + 1] += start[v];
    std::vector<std::uint32_t> around(start.back()), fill(start.begin(), start.end() - 1);
    for (std::uint32_t i = 0; i < faces.size(); ++i)
      for (int j = 0; j < 4; ++j)
        if (j != faces[i].f) around[fill[m.tets[faces[i].root][j]]++] = i;
    const double cosFeature = std::cos(kFeatureAngleDeg * M_PI / 180.0);
    boundaryNormals.assign(faces.size(), {});
    for (std::uint32_t i = 0; i < faces.size(); ++i) {
      const Face& fc = faces[i];
      for (int j = 0; j < 4; ++j) {
        if (j == fc.f) continue;
        const std::uint32_t v = m.tets[fc.root][j];
        double sum[3] = {0.0, 0.0, 0.0};
        for (std::uint32_t q = start[v]; q < start[v + 1]; ++q) {
          const Face& o = faces[around[q]];
          if (o.unit[0] * fc.unit[0] + o.unit[1] * fc.unit[1] + o.unit[2] * fc.unit[2] < cosFeature)
            continue;
          for (int d = 0; d < 3; ++d) sum[d] += o.areaNormal[d];
        }
        const double l = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
        for (int d = 0; d < 3; ++d)
          boundaryNormals[i][j][d] = static_cast<float>(l > 0.0 ? sum[d] / l : fc.unit[d]);
      }
    }
  }

  /// Shades one triangle and appends it to its root's cache.
  void addTriangle(RootTris& rt, const core::VisibleTriangle& t) const {
    const auto& c = t.corners;
    const double u[3] = {c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]};
    const double v[3] = {c[2][0] - c[0][0], c[2][1] - c[0][1], c[2][2] - c[0][2]};
    double fn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0]};
    const double fl = std::sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
    if (fl > 0.0)
      for (double& x : fn) x /= fl;
    float out[9];
    int face = -1;
    if (t.onBoundary) {
      // The root face holding the triangle: the vertex slot with zero weight at all corners.
      for (int j = 0; j < 4 && face < 0; ++j)
        if (t.bary[0][j] == 0.0 && t.bary[1][j] == 0.0 && t.bary[2][j] == 0.0) face = j;
    }
    const std::int32_t bf = face >= 0 ? boundaryFaceOf[4 * std::size_t{t.root} + face] : -1;
    for (int k = 0; k < 3; ++k) {
      double n[3] = {fn[0], fn[1], fn[2]};
      if (bf >= 0) {
        const auto& bn = boundaryNormals[static_cast<std::size_t>(bf)];
        n[0] = n[1] = n[2] = 0.0;
        for (int j = 0; j < 4; ++j) {
          if (j == face) continue;
          for (int d = 0; d < 3; ++d) n[d] += t.bary[k][j] * bn[j][d];
        }
      } else if (!eroded.empty()) {
        const CachedNormal& h = cachedCapsuleNormal(c[k]);
        if (h.weight > 0.0)
          for (int d = 0; d < 3; ++d) n[d] = (1.0 - h.weight) * fn[d] + h.weight * h.normal[d];
      }
      double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (l <= 1e-12) {
        for (int d = 0; d < 3; ++d) n[d] = fn[d];
        l = 1.0;
      }
      for (int d = 0; d < 3; ++d) out[3 * k + d] = static_cast<float>(n[d] / l);
    }
    const std::size_t at = rt.pos.size();
    rt.pos.resize(at + 9);
    rt.nrm.resize(at + 9);
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) rt.pos[at + 3 * k + d] = static_cast<float>(c[k][d]);
    std::memcpy(&rt.nrm[at], out, sizeof out);
    rt.cell.push_back(static_cast<std::uint8_t>(t.cell));
  }

  // capsuleNormal per distinct corner of one extraction (a vertex is shared by about six
  // triangles): an open-addressing table keyed by the exact coordinates, emptied between
  // extractions by a generation stamp rather than by clearing.
  struct CachedNormal {
    core::Vec3 x{};
    double weight = 0.0;
    double normal[3] = {0.0, 0.0, 0.0};
  };
  /// Per root: the size of its deepest sub-tets (longest root edge / 2^dMax). A vertex of a cut
  /// lies within about that distance of the capsule that cut it (a limit leaf is erased by its
  /// centroid), so the shading band is at least that wide; minBand is the current root's.
  std::vector<double> leafSize;
  double maxLeafSize = 0.0;
  mutable double minBand = 0.0;
  mutable std::vector<CachedNormal> normalSlots;
  mutable std::vector<std::uint32_t> normalStamp;
  mutable std::uint32_t normalGen = 0;
  mutable std::size_t normalCount = 0;

  void newNormalCache() const {
    if (normalSlots.empty()) {
      normalSlots.resize(4096);
      normalStamp.assign(4096, 0);
    }
    if (++normalGen == 0) {  // wrapped: really clear once
      std::fill(normalStamp.begin(), normalStamp.end(), 0);
      normalGen = 1;
    }
    normalCount = 0;
  }

  const CachedNormal& cachedCapsuleNormal(const core::Vec3& x) const {
    if (2 * (normalCount + 1) > normalSlots.size()) growNormalCache();
    const std::size_t mask = normalSlots.size() - 1;
    std::size_t i = PointKeyHash{}(PointKey{x[0], x[1], x[2]}) & mask;
    while (normalStamp[i] == normalGen) {
      if (normalSlots[i].x == x) return normalSlots[i];
      i = (i + 1) & mask;
    }
    normalStamp[i] = normalGen;
    CachedNormal& e = normalSlots[i];
    e.x = x;
    e.weight = capsuleNormal(x.data(), e.normal);
    ++normalCount;
    return e;
  }

  void growNormalCache() const {
    std::vector<CachedNormal> old;
    std::vector<std::uint32_t> oldStamp;
    old.swap(normalSlots);
    oldStamp.swap(normalStamp);
    normalSlots.resize(2 * old.size());
    normalStamp.assign(2 * old.size(), 0);
    const std::uint32_t gen = normalGen;
    newNormalCache();
    const std::size_t mask = normalSlots.size() - 1;
    for (std::size_t j = 0; j < old.size(); ++j) {
      if (oldStamp[j] != gen) continue;
      std::size_t i = PointKeyHash{}(PointKey{old[j].x[0], old[j].x[1], old[j].x[2]}) & mask;
      while (normalStamp[i] == normalGen) i = (i + 1) & mask;
      normalStamp[i] = normalGen;
      normalSlots[i] = old[j];
      ++normalCount;
    }
  }

  struct CacheSink final : core::VisibleTriangleSink {
    const Impl* impl;
    RootTris* rt;
    void add(const core::VisibleTriangle& t) override { impl->addTriangle(*rt, t); }
  };

  /// Re-extracts the cells `cells` of root r from the mesh.
  void extract(const core::HierarchicalMesh& mesh, std::uint32_t r, std::uint64_t cells) {
    RootTris& rt = rootTris[r];
    if (cells == core::kAllRenderCells) {
      rt.clear();
    } else {
      rt.drop(cells);
    }
    CacheSink sink;
    sink.impl = this;
    sink.rt = &rt;
    newNormalCache();
    minBand = leafSize[r];
    mesh.forEachVisibleTriangle(r, cells, sink);
  }

  /// Replaces root r's triangles with those of `s` (a copy made elsewhere, points per
  /// appendVisibleTriangles): barycentrics are recomputed from the root's vertices so that
  /// original-surface triangles shade as extract() shades them.
  void replaceFrom(std::uint32_t r, const core::SurfaceMesh& s) {
    RootTris& rt = rootTris[r];
    rt.clear();
    const auto& p = rootPts[r];
    const double e[3][3] = {{p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]},
                            {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]},
                            {p[3][0] - p[0][0], p[3][1] - p[0][1], p[3][2] - p[0][2]}};
    auto det = [](const double* a, const double* b, const double* c) {
      return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    };
    const double vol = det(e[0], e[1], e[2]);
    const double tol = 1e-9;
    core::VisibleTriangle t;
    t.root = r;
    t.cell = 0;
    newNormalCache();
    minBand = leafSize[r];
    for (const auto& tri : s.triangles) {
      for (int k = 0; k < 3; ++k) {
        const double* x = &s.points[3 * tri[k]];
        for (int d = 0; d < 3; ++d) t.corners[k][d] = x[d];
        const double q[3] = {x[0] - p[0][0], x[1] - p[0][1], x[2] - p[0][2]};
        const double b1 = vol != 0.0 ? det(q, e[1], e[2]) / vol : 0.0;
        const double b2 = vol != 0.0 ? det(e[0], q, e[2]) / vol : 0.0;
        const double b3 = vol != 0.0 ? det(e[0], e[1], q) / vol : 0.0;
        t.bary[k] = {1.0 - b1 - b2 - b3, b1, b2, b3};
      }
      t.onBoundary = false;
      for (int j = 0; j < 4; ++j) {
        if (std::abs(t.bary[0][j]) < tol && std::abs(t.bary[1][j]) < tol &&
            std::abs(t.bary[2][j]) < tol && boundaryFaceOf[4 * std::size_t{r} + j] >= 0) {
          for (auto& b : t.bary) b[j] = 0.0;
          t.onBoundary = true;
          break;
        }
      }
      addTriangle(rt, t);
    }
  }

  /// Gives chunk c the poly data of its roots' cached triangles. The chunk keeps its poly data
  /// and arrays: they are resized and refilled (the corner layout makes the cells the identity,
  /// so only a grown tail needs new ids), which avoids creating and collecting VTK objects on
  /// every erosion step.
  void assemble(Chunk& c) {
    std::size_t nt = 0;
    for (std::uint32_t r : c.roots) nt += rootTris[r].cell.size();
    c.triangles = nt;
    if (!c.polyData) {
      c.polyData = vtkSmartPointer<vtkPolyData>::New();
      c.coords = vtkSmartPointer<vtkFloatArray>::New();
      c.coords->SetNumberOfComponents(3);
      c.normals = vtkSmartPointer<vtkFloatArray>::New();
      c.normals->SetName("Normals");
      c.normals->SetNumberOfComponents(3);
      c.offsets = vtkSmartPointer<vtkIdTypeArray>::New();
      c.connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
      vtkNew<vtkPoints> points;
      points->SetData(c.coords);
      c.polyData->SetPoints(points);
      c.polys = vtkSmartPointer<vtkCellArray>::New();
      c.polyData->GetPointData()->SetNormals(c.normals);
      c.mapper->SetInputData(c.polyData);
    }
    // Grow with headroom: VTK's SetNumberOfTuples reallocates (and drops the data) whenever the
    // array grows past its allocation, and fresh pages cost page faults on every step.
    const auto n = static_cast<vtkIdType>(nt);
    bool refillIds = false;
    if (n > c.capacity) {
      c.capacity = n + n / 2 + 64;
      c.coords->Allocate(9 * c.capacity);
      c.normals->Allocate(9 * c.capacity);
      c.offsets->Allocate(c.capacity + 1);
      c.connectivity->Allocate(3 * c.capacity);
      refillIds = true;
    }
    c.coords->SetNumberOfTuples(3 * n);
    c.normals->SetNumberOfTuples(3 * n);
    float* xyz = c.coords->GetPointer(0);
    float* nrm = c.normals->GetPointer(0);
    for (std::uint32_t r : c.roots) {
      const RootTris& rt = rootTris[r];
      if (rt.cell.empty()) continue;
      std::memcpy(xyz, rt.pos.data(), rt.pos.size() * sizeof(float));
      std::memcpy(nrm, rt.nrm.data(), rt.nrm.size() * sizeof(float));
      xyz += rt.pos.size();
      nrm += rt.nrm.size();
    }
    // The ids are the identity (corner 3t+k of triangle t): only a grown tail needs writing.
    const vtkIdType from = refillIds ? 0 : std::min(c.filledIds, n);
    c.offsets->SetNumberOfValues(n + 1);
    c.connectivity->SetNumberOfValues(3 * n);
    vtkIdType* off = c.offsets->GetPointer(0);
    vtkIdType* con = c.connectivity->GetPointer(0);
    for (vtkIdType t = from; t <= n; ++t) off[t] = 3 * t;
    for (vtkIdType i = 3 * from; i < 3 * n; ++i) con[i] = i;
    c.filledIds = n;  // a shrinking SetNumberOfValues drops the values past n
    c.polys->SetData(c.offsets, c.connectivity);
    c.polyData->SetPolys(c.polys);
    c.coords->Modified();
    c.normals->Modified();
    c.offsets->Modified();
    c.connectivity->Modified();
    c.polyData->GetPoints()->Modified();
    // The cell map a picker built (GetCell) indexes the old polys: drop it, it is rebuilt lazily.
    c.polyData->DeleteCells();
    c.polyData->Modified();
  }

  static long long cellKey(long long i, long long j, long long k) {
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  }

  void rebuildGrid() {
    erodedGrid.clear();
    double rMax = 0.0;
    for (const auto& c : eroded) rMax = std::max(rMax, c.radius);
    gridCell = std::max(2.0 * rMax, 1e-3);
    for (std::uint32_t i = 0; i < eroded.size(); ++i) insertIntoGrid(i);
  }

  void insertIntoGrid(std::uint32_t id) {
    const core::Capsule& c = eroded[id];
    const double pad = c.radius + 2.0 * (c.radius * kSphereBand + kSphereBandMm + maxLeafSize);
    long long lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = static_cast<long long>(std::floor((std::min(c.a[k], c.b[k]) - pad) / gridCell));
      hi[k] = static_cast<long long>(std::floor((std::max(c.a[k], c.b[k]) + pad) / gridCell));
    }
    for (long long i = lo[0]; i <= hi[0]; ++i)
      for (long long j = lo[1]; j <= hi[1]; ++j)
        for (long long k = lo[2]; k <= hi[2]; ++k) erodedGrid[cellKey(i, j, k)].push_back(id);
  }

  /// Paper §4's drawback fixed: a vertex left by the erosion lies (up to a sub-tet) on the
  /// boundary of the capsule that cut it, so the capsule's own surface normal (towards its axis)
  /// is the normal of the cut, however jagged the sub-tet faces are. Returns the weight (1 inside
  /// the capsule and a band outside it, fading to 0 across a second band; 0 far from every
  /// capsule) and the normal in n.
  double capsuleNormal(const double* x, double* n) const {
    const auto it = erodedGrid.find(cellKey(static_cast<long long>(std::floor(x[0] / gridCell)),
                                            static_cast<long long>(std::floor(x[1] / gridCell)),
                                            static_cast<long long>(std::floor(x[2] / gridCell))));
    if (it == erodedGrid.end()) return 0.0;
    double best = -1.0;
    double bestW = 0.0;
    for (std::uint32_t id : it->second) {
      const core::Capsule& c = eroded[id];
      // Full weight up to one band outside the capsule (where the vertices of kept limit
      // sub-tets lie), fading to 0 across a second band.
      const double band = std::max(c.radius * kSphereBand + kSphereBandMm, minBand);
      const double reach = c.radius + 2.0 * band;
      double ab[3], ax[3];
      double len2 = 0.0, t = 0.0;
      for (int k = 0; k < 3; ++k) {
        ab[k] = c.b[k] - c.a[k];
        ax[k] = x[k] - c.a[k];
        len2 += ab[k] * ab[k];
        t += ab[k] * ax[k];
      }
      t = len2 > 0.0 ? std::clamp(t / len2, 0.0, 1.0) : 0.0;
      double d[3], dist2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        d[k] = c.a[k] + t * ab[k] - x[k];  // towards the axis: out of the material
        dist2 += d[k] * d[k];
      }
      if (dist2 > reach * reach || dist2 < 1e-18) continue;
      const double dist = std::sqrt(dist2);
      const double w = std::clamp((reach - dist) / band, 0.0, 1.0);
      // The capsule whose surface the vertex is closest to (largest dist/r) made the cut.
      const double score = w + dist / c.radius;
      if (score > best) {
        best = score;
        bestW = w;
        for (int k = 0; k < 3; ++k) n[k] = d[k] / dist;
      }
    }
    return best < 0.0 ? 0.0 : bestW;
  }

  /// Halves a chunk whose surface grew past kMaxChunkTriangles (deep refinement under the burr)
  /// along the longest extent of its roots' centroids, so that later strokes there rebuild
  /// less. Recurses until the pieces are small enough or hold a single root.
  void splitIfLarge(std::size_t idx, std::size_t& rebuilt) {
    if (chunks[idx].triangles <= kMaxChunkTriangles || chunks[idx].roots.size() < 2) return;
    std::vector<std::uint32_t> roots = chunks[idx].roots;
    core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::uint32_t r : roots)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], rootCentroid[r][k]);
        hi[k] = std::max(hi[k], rootCentroid[r][k]);
      }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
    const auto mid = roots.begin() + static_cast<std::ptrdiff_t>(roots.size() / 2);
    std::nth_element(roots.begin(), mid, roots.end(), [&](std::uint32_t a, std::uint32_t b) {
      return rootCentroid[a][axis] < rootCentroid[b][axis];
    });
    chunks[idx].roots.assign(roots.begin(), mid);
    const std::size_t other = chunks.size();
    addChunk().roots.assign(mid, roots.end());
    for (std::uint32_t r : chunks[other].roots) chunkOfRoot[r] = static_cast<std::uint32_t>(other);
    assemble(chunks[idx]);
    assemble(chunks[other]);
    rebuilt += 2;
    splitIfLarge(idx, rebuilt);
    splitIfLarge(other, rebuilt);
  }

  std::size_t totalTriangles() const {
    std::size_t n = 0;
    for (const auto& c : chunks) n += c.triangles;
    return n;
  }

  /// Groups roots into spatial cells of their centroids, about rootsPerChunk roots per cell.
  void assignChunks(const core::TetMesh& roots, std::size_t rootsPerChunk) {
    const std::size_t n = roots.numTets();
    rootCentroid.assign(n, core::Vec3{});
    std::vector<core::Vec3>& centroid = rootCentroid;
    core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::size_t t = 0; t < n; ++t) {
      core::Vec3 c{0, 0, 0};
      for (std::uint32_t v : roots.tets[t]) {
        const core::Vec3 p = roots.point(v);
        for (int k = 0; k < 3; ++k) c[k] += 0.25 * p[k];
      }
      centroid[t] = c;
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], c[k]);
        hi[k] = std::max(hi[k], c[k]);
      }
    }
    // Automatic (0): about 32 roots per chunk, and small meshes (the paper's cube) still get
    // up to 16 chunks so that a stroke rebuilds part of the surface only.
    const double nd = static_cast<double>(n);
    const double target = rootsPerChunk == 0
                              ? std::max({1.0, nd / 32.0, std::min(nd, 16.0)})
                              : std::max(1.0, nd / static_cast<double>(rootsPerChunk));
    double ext[3];
    double volume = 1.0;
    int dims = 0;
    for (int k = 0; k < 3; ++k) {
      ext[k] = hi[k] - lo[k];
      if (ext[k] > 1e-12) {
        volume *= ext[k];
        ++dims;
      }
    }
    const double cell = dims == 0 ? 1.0 : std::pow(volume / target, 1.0 / dims);
    int count[3];
    for (int k = 0; k < 3; ++k)
      count[k] =
          ext[k] > 1e-12 ? std::max(1, static_cast<int>(std::ceil(ext[k] / cell - 1e-6))) : 1;
    std::unordered_map<long long, std::size_t> cellToChunk;
    chunkOfRoot.assign(n, 0);
    for (std::size_t t = 0; t < n; ++t) {
      long long idx = 0;
      for (int k = 0; k < 3; ++k) {
        int i = ext[k] > 1e-12 ? static_cast<int>((centroid[t][k] - lo[k]) / ext[k] * count[k]) : 0;
        i = std::clamp(i, 0, count[k] - 1);
        idx = idx * count[k] + i;
      }
      auto [it, inserted] = cellToChunk.try_emplace(idx, chunks.size());
      if (inserted) addChunk();
      chunks[it->second].roots.push_back(static_cast<std::uint32_t>(t));
      chunkOfRoot[t] = static_cast<std::uint32_t>(it->second);
    }
  }

  std::array<double, 6> surfaceBounds() const {
    std::array<double, 6> b{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
    bool any = false;
    for (const auto& c : chunks) {
      if (c.triangles == 0) continue;
      double cb[6];
      c.mapper->GetInput()->GetBounds(cb);
      for (int k = 0; k < 3; ++k) {
        b[2 * k] = std::min(b[2 * k], cb[2 * k]);
        b[2 * k + 1] = std::max(b[2 * k + 1], cb[2 * k + 1]);
      }
      any = true;
    }
    if (!any) b = {0, 0, 0, 0, 0, 0};
    return b;
  }
};

BoneScene::BoneScene() : impl_(std::make_unique<Impl>()) {}
BoneScene::~BoneScene() = default;

vtkRenderer* BoneScene::renderer() const { return impl_->renderer; }

void BoneScene::setMesh(const core::HierarchicalMesh& mesh, std::size_t rootsPerChunk) {
  const double t0 = seconds();
  impl_->removeChunks();
  impl_->assignChunks(mesh.rootMesh(), rootsPerChunk);
  impl_->prepareRoots(mesh);
  for (std::uint32_t r = 0; r < impl_->rootTris.size(); ++r) {
    if (mesh.isBorderRoot(r)) impl_->extract(mesh, r, core::kAllRenderCells);
  }
  for (auto& c : impl_->chunks) impl_->assemble(c);
  // Splits while drilling take their actors from here (a quarter of the chunks, at most 512).
  impl_->makeSpares(std::min<std::size_t>(512, impl_->chunks.size() / 4 + 8));
  impl_->last = {(seconds() - t0) * 1e3, impl_->chunks.size(), impl_->totalTriangles()};
}

SurfaceUpdateInfo BoneScene::updateRoots(const core::HierarchicalMesh& mesh,
                                         std::span<const std::uint32_t> changedRoots,
                                         std::span<const std::uint64_t> changedCells) {
  const double t0 = seconds();
  std::vector<std::uint32_t> dirty;
  const bool withCells = changedCells.size() == changedRoots.size();
  for (std::size_t i = 0; i < changedRoots.size(); ++i) {
    const std::uint32_t r = changedRoots[i];
    if (r >= impl_->chunkOfRoot.size() || r >= impl_->rootTris.size()) continue;
    impl_->extract(mesh, r, withCells ? changedCells[i] : core::kAllRenderCells);
    dirty.push_back(impl_->chunkOfRoot[r]);
  }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::size_t rebuilt = dirty.size();
  for (std::uint32_t c : dirty) impl_->assemble(impl_->chunks[c]);
  for (std::uint32_t c : dirty) impl_->splitIfLarge(c, rebuilt);
  impl_->last = {(seconds() - t0) * 1e3, rebuilt, impl_->totalTriangles()};
  return impl_->last;
}

SurfaceUpdateInfo BoneScene::updateRootsFrom(const RootTriangles& triangles,
                                             std::span<const std::uint32_t> changedRoots) {
  const double t0 = seconds();
  std::vector<std::uint32_t> dirty;
  for (std::uint32_t r : changedRoots) {
    if (r < impl_->chunkOfRoot.size()) dirty.push_back(impl_->chunkOfRoot[r]);
  }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  for (std::uint32_t r : changedRoots) {
    if (r >= impl_->rootTris.size()) continue;
    core::SurfaceMesh s;
    triangles(r, s);
    impl_->replaceFrom(r, s);
  }
  for (std::uint32_t c : dirty) impl_->assemble(impl_->chunks[c]);
  impl_->last = {(seconds() - t0) * 1e3, dirty.size(), impl_->totalTriangles()};
  return impl_->last;
}

void BoneScene::setStaticSurface(vtkPolyData* surface) {
  const double t0 = seconds();
  impl_->removeChunks();
  auto& c = impl_->addChunk();
  vtkNew<vtkTriangleFilter> tri;
  tri->SetInputData(surface);
  tri->PassLinesOff();
  tri->PassVertsOff();
  tri->Update();
  vtkSmartPointer<vtkPolyData> pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(tri->GetOutput()->GetPoints());
  pd->SetPolys(tri->GetOutput()->GetPolys());
  c.triangles = static_cast<std::size_t>(pd->GetNumberOfPolys());
  // A file may come from anywhere: let the filter make the orientation consistent.
  c.mapper->SetInputData(withNormals(pd, true));
  impl_->last = {(seconds() - t0) * 1e3, 1, c.triangles};
}

void BoneScene::clearSurface() { impl_->removeChunks(); }

void BoneScene::addErodedCapsule(const core::Capsule& capsule) {
  Impl& d = *impl_;
  d.eroded.push_back(capsule);
  if (d.eroded.size() == 1 || 2.0 * capsule.radius > d.gridCell) {
    d.rebuildGrid();
  } else {
    d.insertIntoGrid(static_cast<std::uint32_t>(d.eroded.size() - 1));
  }
}

void BoneScene::truncateErodedCapsules(std::size_t count) {
  if (count >= impl_->eroded.size()) return;
  impl_->eroded.resize(count);
  impl_->rebuildGrid();
}

std::size_t BoneScene::erodedCapsuleCount() const { return impl_->eroded.size(); }

std::span<const core::Capsule> BoneScene::erodedCapsules() const { return impl_->eroded; }

std::size_t BoneScene::triangleCount() const { return impl_->totalTriangles(); }

std::array<double, 6> BoneScene::bounds() const { return impl_->surfaceBounds(); }

std::vector<vtkProp*> BoneScene::surfaceProps() const {
  std::vector<vtkProp*> props;
  for (const auto& c : impl_->chunks) props.push_back(c.actor);
  return props;
}

void BoneScene::setDrill(const DrillPose& pose) {
  Impl& d = *impl_;
  const double r = std::max(pose.burrRadius, 1e-3);
  if (r != d.drillRadius) {
    d.drillRadius = r;
    d.burrSource->SetRadius(r);
    const double shaftLength = std::max(12.0 * r, 15.0);
    d.shaftSource->SetRadius(0.35 * r);
    d.shaftSource->SetHeight(shaftLength);
    d.shaftSource->SetCenter(0.0, 0.5 * shaftLength, 0.0);
    const double handleLength = std::max(30.0 * r, 40.0);
    d.handleSource->SetRadius(std::max(1.6 * r, 3.0));
    d.handleSource->SetHeight(handleLength);
    d.handleSource->SetCenter(0.0, shaftLength + 0.5 * handleLength, 0.0);
  }
  // Rotation taking +y onto the axis: about y x axis by the angle between them.
  core::Vec3 a = pose.axis;
  const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  if (len > 1e-12) {
    for (double& v : a) v /= len;
  } else {
    a = {0.0, 1.0, 0.0};
  }
  const double angle = std::acos(std::clamp(a[1], -1.0, 1.0)) * 180.0 / M_PI;
  double rx = a[2], rz = -a[0];  // (0,1,0) x a
  if (std::hypot(rx, rz) < 1e-9) {
    rx = 1.0;
    rz = 0.0;
  }
  d.drillTransform->Identity();
  d.drillTransform->PostMultiply();
  d.drillTransform->RotateWXYZ(angle, rx, 0.0, rz);
  d.drillTransform->Translate(pose.center[0], pose.center[1], pose.center[2]);
  d.burrTransform->Identity();
  d.burrTransform->RotateY(pose.spinAngleDeg);
  const double* col = pose.spinning ? kSpinColor : kSteelColor;
  d.burr->GetProperty()->SetColor(col[0], col[1], col[2]);
  setDrillVisible(true);
}

void BoneScene::setDrillVisible(bool visible) {
  impl_->drillShown = visible;
  impl_->burr->SetVisibility(visible);
  impl_->shaft->SetVisibility(visible);
  impl_->handle->SetVisibility(visible);
}

bool BoneScene::drillVisible() const { return impl_->drillShown; }

void BoneScene::applyCamera(CameraPreset preset) {
  core::Vec3 dir{1, -1, 1};
  core::Vec3 up{0, 0, 1};
  switch (preset) {
    case CameraPreset::kIso:
      dir = {1, -1, 0.8};
      break;
    case CameraPreset::kFront:
      dir = {0, -1, 0};
      break;
    case CameraPreset::kBack:
      dir = {0, 1, 0};
      break;
    case CameraPreset::kLeft:
      dir = {1, 0, 0};
      break;
    case CameraPreset::kRight:
      dir = {-1, 0, 0};
      break;
    case CameraPreset::kTop:
      dir = {0, 0, 1};
      up = {0, -1, 0};
      break;
    case CameraPreset::kBottom:
      dir = {0, 0, -1};
      up = {0, -1, 0};
      break;
  }
  auto b = bounds();
  if (b[1] <= b[0] && b[3] <= b[2] && b[5] <= b[4]) b = {-1, 1, -1, 1, -1, 1};
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  const double c[3] = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + dir[0], c[1] + dir[1], c[2] + dir[2]);
  cam->SetViewUp(up[0], up[1], up[2]);
  cam->SetViewAngle(30.0);
  impl_->renderer->ResetCamera(b.data());
  cam->Zoom(1.05);
  impl_->renderer->ResetCameraClippingRange();
}

const SurfaceUpdateInfo& BoneScene::lastUpdate() const { return impl_->last; }

}  // namespace tetdrill::render
