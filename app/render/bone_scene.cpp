// SPDX-License-Identifier: AGPL-3.0-or-later
// BoneScene: the owner of the renderer, its lights, the chunked surface, its shading and the
// drill. The work is done in surface_shading.cpp, chunked_surface.cpp, drill_actor.cpp and
// camera_presets.cpp; this file times the updates and decides which chunks to rebuild.
#include "tetdrill/render/bone_scene.h"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLightKit.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <utility>

#include "chunked_surface.h"
#include "tetdrill/render/surface_shading.h"

namespace tetdrill::render {

vtkSmartPointer<vtkPolyData> smoothedSurface(const core::SurfaceMesh& s) {
  const std::size_t nt = s.triangles.size();
  const std::vector<float> cornerNormals = smoothedCornerNormals(s);
  vtkNew<vtkFloatArray> normals;
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(static_cast<vtkIdType>(3 * nt));
  std::copy(cornerNormals.begin(), cornerNormals.end(), normals->GetPointer(0));
  // Built directly rather than through io::toPolyData: the corner layout is trivial (points 3t,
  // 3t+1, 3t+2 form triangle t).
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(static_cast<vtkIdType>(3 * nt));
  float* xyz = coords->GetPointer(0);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        xyz[9 * t + 3 * k + d] = static_cast<float>(s.points[3 * s.triangles[t][k] + d]);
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

double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Dark gradient background, FXAA, a light kit (the drill's actors come next, then the chunks).
vtkRenderer* setUpRenderer(vtkRenderer* renderer) {
  renderer->GradientBackgroundOn();
  renderer->SetBackground(0.06, 0.07, 0.09);
  renderer->SetBackground2(0.29, 0.32, 0.38);
  renderer->SetUseFXAA(true);
  renderer->SetTwoSidedLighting(true);
  renderer->RemoveAllLights();
  vtkNew<vtkLightKit> lights;
  lights->SetKeyLightIntensity(0.85);
  lights->AddLightsToRenderer(renderer);
  return renderer;
}

}  // namespace

struct BoneScene::Impl {
  vtkNew<vtkRenderer> renderer;
  DrillActor drill{setUpRenderer(renderer)};
  ChunkedSurface surface{renderer};
  SurfaceShading shading;
  SurfaceUpdateInfo last;
  /// Capsules whose effect on the smooth cut is shown (the rest came since the last update).
  std::size_t shownCapsules = 0;
  /// Render cells updateCellsFrom() should have shaded again but no entry carried.
  std::size_t staleSmoothCells = 0;
};

BoneScene::BoneScene() : impl_(std::make_unique<Impl>()) {}
BoneScene::~BoneScene() = default;

vtkRenderer* BoneScene::renderer() const { return impl_->renderer; }

void BoneScene::setMesh(const core::HierarchicalMesh& mesh, std::size_t rootsPerChunk) {
  const double t0 = seconds();
  ChunkedSurface& surface = impl_->surface;
  surface.clear();
  surface.assignChunks(mesh.rootMesh(), rootsPerChunk);
  impl_->shading.setRoots(mesh);
  for (std::uint32_t r = 0; r < surface.rootCount(); ++r) {
    if (mesh.isBorderRoot(r)) surface.extract(mesh, r, core::kAllRenderCells, impl_->shading);
  }
  std::vector<std::uint32_t> rimChunks;  // all chunks are assembled below
  surface.updateRim(impl_->shading, rimChunks);
  for (std::size_t c = 0; c < surface.chunkCount(); ++c) surface.assemble(c);
  impl_->shownCapsules = impl_->shading.capsules().size();
  // Splits while drilling take their actors from here (a quarter of the chunks, at most 512).
  surface.makeSpares(std::min<std::size_t>(512, surface.chunkCount() / 4 + 8));
  impl_->last = {(seconds() - t0) * 1e3, surface.chunkCount(), surface.totalTriangles()};
}

SurfaceUpdateInfo BoneScene::updateRoots(const core::HierarchicalMesh& mesh,
                                         std::span<const std::uint32_t> changedRoots,
                                         std::span<const std::uint64_t> changedCells) {
  const double t0 = seconds();
  ChunkedSurface& surface = impl_->surface;
  std::vector<std::uint32_t> dirty;
  // The smooth cut moves a corner by every capsule near it: a new capsule may move corners of
  // roots and cells that it did not erode. The surface caches each corner's smooth position with
  // a guard; a new capsule projects again the corners it may move, and the cells of those whose
  // position changed are re-extracted too (the other corners come from the cache).
  std::vector<std::uint32_t> roots(changedRoots.begin(), changedRoots.end());
  std::vector<std::uint64_t> cells(roots.size(), core::kAllRenderCells);
  if (changedCells.size() == changedRoots.size()) {
    cells.assign(changedCells.begin(), changedCells.end());
  }
  // The exact faces too: a new capsule changes the capsule normal of cut corners near it
  // (SurfaceShading::normalReach), and the cells of those whose normal changed are shaded again.
  {
    const auto caps = impl_->shading.capsules();
    if (impl_->shownCapsules < caps.size()) {
      surface.invalidateSmooth(caps.subspan(impl_->shownCapsules), impl_->shading, roots, cells,
                               dirty);
    }
    impl_->shownCapsules = caps.size();
    // One extraction per root, with the union of its cells.
    std::vector<std::size_t> order(roots.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return roots[a] < roots[b]; });
    std::vector<std::uint32_t> r2;
    std::vector<std::uint64_t> c2;
    for (const std::size_t i : order) {
      if (!r2.empty() && r2.back() == roots[i]) {
        c2.back() |= cells[i];
      } else {
        r2.push_back(roots[i]);
        c2.push_back(cells[i]);
      }
    }
    roots.swap(r2);
    cells.swap(c2);
  }
  std::vector<std::uint32_t> changedSorted(changedRoots.begin(), changedRoots.end());
  std::sort(changedSorted.begin(), changedSorted.end());
  for (std::size_t i = 0; i < roots.size(); ++i) {
    const std::uint32_t r = roots[i];
    if (r >= surface.chunkedRootCount() || r >= surface.rootCount()) continue;
    if (!mesh.isBorderRoot(r) &&
        !std::binary_search(changedSorted.begin(), changedSorted.end(), r)) {
      continue;  // only near the capsule: nothing shown, nothing was
    }
    surface.extract(mesh, r, cells[i], impl_->shading);
    dirty.push_back(surface.chunkOf(r));
  }
  surface.updateRim(impl_->shading, dirty);  // corners that joined the rim, in every root
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::size_t rebuilt = dirty.size();
  for (std::uint32_t c : dirty) surface.assembleOrSplit(c, rebuilt);
  impl_->last = {(seconds() - t0) * 1e3, rebuilt, surface.totalTriangles()};
  return impl_->last;
}

SurfaceUpdateInfo BoneScene::updateCellsFrom(std::span<const RootCells> changes) {
  const double t0 = seconds();
  ChunkedSurface& surface = impl_->surface;
  std::vector<std::uint32_t> dirty;
  dirty.reserve(changes.size());
  // The smooth cut, as updateRoots() does it: the new capsules project again the cached corners
  // they may move, and only the cells of those that moved (and the cells the mesh changed in) are
  // shaded again, from the entries' triangles; the other corners come from the cache. The entries
  // carry every cell a new capsule may move (SurfaceShading::rootsNear), most of them unchanged.
  // The exact faces as well: their cut corners' capsule normals (invalidateSmooth).
  std::vector<std::pair<std::uint32_t, std::uint64_t>> moved;  // (root, cells), sorted
  {
    std::vector<std::uint32_t> roots;
    std::vector<std::uint64_t> cells;
    const auto caps = impl_->shading.capsules();
    if (impl_->shownCapsules < caps.size()) {
      surface.invalidateSmooth(caps.subspan(impl_->shownCapsules), impl_->shading, roots, cells,
                               dirty);
    }
    moved.reserve(roots.size());
    for (std::size_t i = 0; i < roots.size(); ++i) moved.emplace_back(roots[i], cells[i]);
    std::sort(moved.begin(), moved.end());
    std::size_t w = 0;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      if (w > 0 && moved[w - 1].first == moved[i].first) {
        moved[w - 1].second |= moved[i].second;
      } else {
        moved[w++] = moved[i];
      }
    }
    moved.resize(w);
  }
  impl_->shownCapsules = impl_->shading.capsules().size();
  auto movedIn = [&](std::uint32_t root) -> std::uint64_t* {
    const auto it = std::lower_bound(moved.begin(), moved.end(),
                                     std::pair<std::uint32_t, std::uint64_t>{root, 0});
    return it != moved.end() && it->first == root ? &it->second : nullptr;
  };
  for (const RootCells& c : changes) {
    if (c.root >= surface.chunkedRootCount() || c.root >= surface.rootCount()) continue;
    std::uint64_t cells = c.cells;
    {
      std::uint64_t* m = movedIn(c.root);
      std::uint64_t want = c.changed | (m != nullptr ? *m : 0);
      // With the first cell of each group and cell 0 (a shallow leaf's tags, kRenderCellDepth).
      for (int g = 0; g < 8; ++g) {
        if ((want >> (8 * g)) & 0xFFu) want |= std::uint64_t{1} << (8 * g);
      }
      if (want != 0) want |= 1u;
      cells &= want;
      if (m != nullptr) *m &= ~c.cells;  // covered by this entry
    }
    if (cells == 0) continue;
    surface.replaceCells(c.root, cells, c.triangles, impl_->shading);
    dirty.push_back(surface.chunkOf(c.root));
  }
  surface.updateRim(impl_->shading, dirty);  // corners that joined the rim, in every root
  // Cells whose corners moved but that no entry carried stay as they were (none, when the
  // entries come from rootsNear: its reach bounds every guard).
  for (const auto& [root, cells] : moved) {
    if (cells != 0) impl_->staleSmoothCells += static_cast<std::size_t>(std::popcount(cells));
  }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::size_t rebuilt = dirty.size();
  for (std::uint32_t c : dirty) surface.assembleOrSplit(c, rebuilt);
  impl_->last = {(seconds() - t0) * 1e3, rebuilt, surface.totalTriangles()};
  return impl_->last;
}

std::function<void(const core::Capsule&, std::vector<std::uint32_t>&, std::vector<std::uint64_t>&)>
BoneScene::rootsNearCopy() const {
  return impl_->shading.rootsNearCopy();
}

void BoneScene::setStaticSurface(vtkPolyData* surface) {
  const double t0 = seconds();
  impl_->surface.clear();
  vtkNew<vtkTriangleFilter> tri;
  tri->SetInputData(surface);
  tri->PassLinesOff();
  tri->PassVertsOff();
  tri->Update();
  vtkSmartPointer<vtkPolyData> pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(tri->GetOutput()->GetPoints());
  pd->SetPolys(tri->GetOutput()->GetPolys());
  const auto triangles = static_cast<std::size_t>(pd->GetNumberOfPolys());
  // A file may come from anywhere: let the filter make the orientation consistent.
  impl_->surface.setStatic(withNormals(pd, true), triangles);
  impl_->last = {(seconds() - t0) * 1e3, 1, triangles};
}

void BoneScene::clearSurface() { impl_->surface.clear(); }

void BoneScene::addErodedCapsule(const core::Capsule& capsule) {
  impl_->shading.addCapsule(capsule);
}

void BoneScene::truncateErodedCapsules(std::size_t count) {
  impl_->shading.truncateCapsules(count);
  impl_->shownCapsules = std::min(impl_->shownCapsules, count);
  impl_->surface.clearSmoothCache();  // removed capsules: cached corners may be wrong
}

std::size_t BoneScene::smoothProjections() const { return impl_->surface.smoothProjections(); }

SurfaceWorkCounts BoneScene::workCounts() const { return impl_->surface.workCounts(); }

std::size_t BoneScene::staleSmoothCells() const { return impl_->staleSmoothCells; }

void BoneScene::setSmoothGuardSlack(double mm) { impl_->surface.setGuardSlack(mm); }

void BoneScene::setSmoothCornerMemos(bool on) { impl_->surface.setCornerMemos(on); }

void BoneScene::setSmoothReshadeInPlace(bool on) { impl_->surface.setReshadeInPlace(on); }

void BoneScene::setSmoothRimFromCutFaces(bool on) {
  impl_->shading.setRimFromCutFaces(on);
  impl_->surface.clearSmoothCache();
}

void BoneScene::setSmoothOrientFolds(bool on) { impl_->shading.setOrientFolds(on); }

void BoneScene::setSmoothCuts(bool on) {
  // Capsules added while off did not invalidate the cache.
  if (on != impl_->shading.smoothCuts()) impl_->surface.clearSmoothCache();
  impl_->shading.setSmoothCuts(on);
}

bool BoneScene::smoothCuts() const { return impl_->shading.smoothCuts(); }

std::size_t BoneScene::erodedCapsuleCount() const { return impl_->shading.capsules().size(); }

std::span<const core::Capsule> BoneScene::erodedCapsules() const {
  return impl_->shading.capsules();
}

std::size_t BoneScene::triangleCount() const { return impl_->surface.totalTriangles(); }

std::array<double, 6> BoneScene::bounds() const { return impl_->surface.bounds(); }

std::vector<vtkProp*> BoneScene::surfaceProps() const { return impl_->surface.props(); }

void BoneScene::setDrill(const DrillPose& pose) { impl_->drill.setPose(pose); }

void BoneScene::setDrillVisible(bool visible) { impl_->drill.setVisible(visible); }

bool BoneScene::drillVisible() const { return impl_->drill.visible(); }

void BoneScene::applyCamera(CameraPreset preset) {
  applyCameraPreset(impl_->renderer, preset, bounds());
}

CameraFrame BoneScene::cameraFrame() const { return render::cameraFrame(impl_->renderer); }

const SurfaceUpdateInfo& BoneScene::lastUpdate() const { return impl_->last; }

}  // namespace tetdrill::render
