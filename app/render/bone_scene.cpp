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
constexpr std::size_t kMaxChunkTriangles = 4000;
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

/// Builds the chunk's poly data with smoothed, crease-preserving normals, faster than
/// vtkPolyDataNormals on the small pieces rebuilt per erosion step. Points are merged exactly
/// first (a sub-tet vertex shared by several roots appears once per root in
/// appendVisibleTriangles' output). Every triangle corner then gets the area-weighted mean of the
/// normals of the triangles around its vertex that lie within kFeatureAngleDeg of its own
/// triangle (so the cube's edges stay sharp), and corners are emitted unshared (3 points per
/// triangle) so that no splitting bookkeeping is needed.
/// Per merged vertex: a normal to blend in and its weight (0: none), see capsuleNormal.
using VertexNormalHook = std::function<double(const double* x, double* n)>;

vtkSmartPointer<vtkPolyData> smoothedPolyData(const core::SurfaceMesh& s,
                                              const VertexNormalHook& hook = {}) {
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

  // Optional override per merged vertex (the eroding capsule's normal), computed once per vertex.
  std::vector<float> hookWeight;
  std::vector<std::array<double, 3>> hookNormal;
  if (hook) {
    hookWeight.assign(nv, 0.0f);
    hookNormal.resize(nv);
    std::vector<char> done(nv, 0);
    for (std::size_t i = 0; i < nIn; ++i) {
      const std::uint32_t v = remap[i];
      if (done[v]) continue;
      done[v] = 1;
      hookWeight[v] = static_cast<float>(hook(&s.points[3 * i], hookNormal[v].data()));
    }
  }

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
      if (!hookWeight.empty() && hookWeight[v] > 0.0f) {
        const double w = hookWeight[v];
        double m = 0.0;
        for (int d = 0; d < 3; ++d) {
          n[d] = (1.0 - w) * n[d] + w * hookNormal[v][d];
          m += n[d] * n[d];
        }
        m = std::sqrt(m);
        if (m > 1e-9)
          for (double& x : n) x /= m;
      }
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

/// Smoothed point normals with feature edges split (see kFeatureAngleDeg). Triangles already
/// face outward (core's SurfaceMesh contract), so no reorientation.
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

vtkSmartPointer<vtkPolyData> smoothedSurface(const core::SurfaceMesh& surface) {
  return smoothedPolyData(surface);
}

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
    chunks.clear();
    chunkOfRoot.clear();
  }

  Chunk& addChunk() {
    Chunk c;
    c.mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    c.mapper->ScalarVisibilityOff();
    c.actor = vtkSmartPointer<vtkActor>::New();
    c.actor->SetMapper(c.mapper);
    styleBone(c.actor);
    renderer->AddActor(c.actor);
    chunks.push_back(std::move(c));
    return chunks.back();
  }

  void rebuild(const core::HierarchicalMesh& mesh, Chunk& c) {
    core::SurfaceMesh s;
    for (std::uint32_t r : c.roots) mesh.appendVisibleTriangles(r, s);
    show(s, c);
  }

  /// Gives chunk c the poly data of its triangles s.
  void show(const core::SurfaceMesh& s, Chunk& c) {
    c.triangles = s.triangles.size();
    vtkSmartPointer<vtkPolyData> pd =
        eroded.empty() ? smoothedPolyData(s)
                       : smoothedPolyData(
                             s, [this](const double* x, double* n) { return capsuleNormal(x, n); });
    c.mapper->SetInputData(pd);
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
    const double pad = c.radius * (1.0 + kSphereBand) + kSphereBandMm;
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
  /// is the normal of the cut, however jagged the sub-tet faces are. Returns the weight (1 on and
  /// inside the capsule, fading to 0 across a thin band outside it; 0 far from every capsule)
  /// and the normal in n.
  double capsuleNormal(const double* x, double* n) const {
    const auto it = erodedGrid.find(cellKey(static_cast<long long>(std::floor(x[0] / gridCell)),
                                            static_cast<long long>(std::floor(x[1] / gridCell)),
                                            static_cast<long long>(std::floor(x[2] / gridCell))));
    if (it == erodedGrid.end()) return 0.0;
    double best = -1.0;
    double bestW = 0.0;
    for (std::uint32_t id : it->second) {
      const core::Capsule& c = eroded[id];
      const double band = c.radius * kSphereBand + kSphereBandMm;
      const double reach = c.radius + band;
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
  void splitIfLarge(const core::HierarchicalMesh& mesh, std::size_t idx, std::size_t& rebuilt) {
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
    rebuild(mesh, chunks[idx]);
    rebuild(mesh, chunks[other]);
    rebuilt += 2;
    splitIfLarge(mesh, idx, rebuilt);
    splitIfLarge(mesh, other, rebuilt);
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
  for (auto& c : impl_->chunks) impl_->rebuild(mesh, c);
  impl_->last = {(seconds() - t0) * 1e3, impl_->chunks.size(), impl_->totalTriangles()};
}

SurfaceUpdateInfo BoneScene::updateRoots(const core::HierarchicalMesh& mesh,
                                         std::span<const std::uint32_t> changedRoots) {
  const double t0 = seconds();
  std::vector<std::uint32_t> dirty;
  for (std::uint32_t r : changedRoots) {
    if (r < impl_->chunkOfRoot.size()) dirty.push_back(impl_->chunkOfRoot[r]);
  }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::size_t rebuilt = dirty.size();
  for (std::uint32_t c : dirty) impl_->rebuild(mesh, impl_->chunks[c]);
  for (std::uint32_t c : dirty) impl_->splitIfLarge(mesh, c, rebuilt);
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
  for (std::uint32_t c : dirty) {
    core::SurfaceMesh s;
    for (std::uint32_t r : impl_->chunks[c].roots) triangles(r, s);
    impl_->show(s, impl_->chunks[c]);
  }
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
