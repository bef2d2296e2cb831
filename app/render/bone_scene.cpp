// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/bone_scene.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCylinderSource.h>
#include <vtkDataArray.h>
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
/// Width of the band around a drilled capsule whose vertices take the capsule's normal: a
/// fraction of its radius plus a fixed part (about a deep sub-tet), see applySphereNormals.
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

/// Merges points exactly (a sub-tet vertex shared by several roots appears once per root in
/// appendVisibleTriangles' output; smoothing needs them shared) and converts via io.
vtkSmartPointer<vtkPolyData> mergedPolyData(const core::SurfaceMesh& s) {
  std::unordered_map<PointKey, std::uint32_t, PointKeyHash> ids;
  ids.reserve(s.points.size() / 3);
  std::vector<std::uint32_t> remap(s.points.size() / 3);
  core::SurfaceMesh merged;
  merged.points.reserve(s.points.size());
  for (std::size_t i = 0; i < remap.size(); ++i) {
    const PointKey k{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
    auto [it, inserted] = ids.try_emplace(k, static_cast<std::uint32_t>(ids.size()));
    if (inserted) merged.points.insert(merged.points.end(), {k.x, k.y, k.z});
    remap[i] = it->second;
  }
  merged.triangles.reserve(s.triangles.size());
  for (const auto& t : s.triangles)
    merged.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  return io::toPolyData(merged);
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
    c.triangles = s.triangles.size();
    vtkSmartPointer<vtkPolyData> pd = withNormals(mergedPolyData(s), false);
    applySphereNormals(pd);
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
  /// is the normal of the cut, however jagged the sub-tet faces are. Vertices in a thin band
  /// around a capsule are blended towards that normal; others keep the smoothed mesh normal.
  void applySphereNormals(vtkPolyData* pd) const {
    if (eroded.empty() || pd->GetNumberOfPoints() == 0) return;
    vtkDataArray* normals = pd->GetPointData()->GetNormals();
    if (normals == nullptr) return;
    for (vtkIdType p = 0; p < pd->GetNumberOfPoints(); ++p) {
      double x[3];
      pd->GetPoint(p, x);
      const auto it = erodedGrid.find(cellKey(static_cast<long long>(std::floor(x[0] / gridCell)),
                                              static_cast<long long>(std::floor(x[1] / gridCell)),
                                              static_cast<long long>(std::floor(x[2] / gridCell))));
      if (it == erodedGrid.end()) continue;
      double best = -1.0;
      double bestN[3] = {0, 0, 0};
      for (std::uint32_t id : it->second) {
        const core::Capsule& c = eroded[id];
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
        const double dist = std::sqrt(dist2);
        const double band = c.radius * kSphereBand + kSphereBandMm;
        if (dist > c.radius + band || dist < 1e-9) continue;
        // Weight 1 on and inside the capsule's surface, fading to 0 at the band's outer edge.
        const double w = std::clamp((c.radius + band - dist) / band, 0.0, 1.0);
        // The capsule whose surface the vertex is closest to (largest dist/r) made the cut.
        const double score = w + dist / c.radius;
        if (score > best) {
          best = score;
          for (int k = 0; k < 3; ++k) bestN[k] = w * d[k] / dist;
        }
      }
      if (best < 0.0) continue;
      double n[3];
      normals->GetTuple(p, n);
      const double w = std::sqrt(bestN[0] * bestN[0] + bestN[1] * bestN[1] + bestN[2] * bestN[2]);
      double m[3], len = 0.0;
      for (int k = 0; k < 3; ++k) {
        m[k] = (1.0 - w) * n[k] + bestN[k];
        len += m[k] * m[k];
      }
      len = std::sqrt(len);
      if (len < 1e-9) continue;
      for (double& v : m) v /= len;
      normals->SetTuple(p, m);
    }
  }

  std::size_t totalTriangles() const {
    std::size_t n = 0;
    for (const auto& c : chunks) n += c.triangles;
    return n;
  }

  /// Groups roots into spatial cells of their centroids, about rootsPerChunk roots per cell.
  void assignChunks(const core::TetMesh& roots, std::size_t rootsPerChunk) {
    const std::size_t n = roots.numTets();
    std::vector<core::Vec3> centroid(n);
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
  for (std::uint32_t c : dirty) impl_->rebuild(mesh, impl_->chunks[c]);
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
