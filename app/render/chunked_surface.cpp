// SPDX-License-Identifier: AGPL-3.0-or-later
#include "chunked_surface.h"

#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

namespace tetdrill::render {

namespace {

/// Colour of cortical bone under the OR lights (ivory).
constexpr double kBoneColor[3] = {0.90, 0.86, 0.76};
/// A chunk holding more triangles than this after an update is split in two (splitIfLarge).
constexpr std::size_t kMaxChunkTriangles = 1500;

void styleBone(vtkActor* actor) {
  vtkProperty* p = actor->GetProperty();
  p->SetColor(kBoneColor[0], kBoneColor[1], kBoneColor[2]);
  p->SetAmbient(0.12);
  p->SetDiffuse(0.82);
  p->SetSpecular(0.18);
  p->SetSpecularPower(24.0);
  p->SetInterpolationToPhong();
}

}  // namespace

void ChunkedSurface::RootTris::clear() {
  pos.clear();
  nrm.clear();
  cell.clear();
  ids.clear();
}

void ChunkedSurface::RootTris::drop(std::uint64_t cells) {
  std::size_t w = 0;
  for (std::size_t t = 0; t < cell.size(); ++t) {
    if ((cells >> cell[t]) & 1u) continue;
    if (w != t) {
      std::memcpy(&pos[9 * w], &pos[9 * t], 9 * sizeof(float));
      std::memcpy(&nrm[9 * w], &nrm[9 * t], 9 * sizeof(float));
      cell[w] = cell[t];
      ids[w] = ids[t];
    }
    ++w;
  }
  pos.shrink(9 * w);
  nrm.shrink(9 * w);
  cell.resize(w);
  ids.resize(w);
}

void ChunkedSurface::Floats::grow() {
  // From 7 triangles (most roots of a mesh show a few): the memory first touched is most of
  // what loading a mesh costs. A power of two bytes, as the pool's blocks are: a multiple of 9
  // floats (36 bytes a triangle) is just past one, and took a block 1.78 times its size.
  const std::size_t cap = std::max<std::size_t>(2 * cap_, 64);
  // Not initialised: only [0, n_) is read.
  auto* q = static_cast<float*>(mr_->allocate(cap * sizeof(float), alignof(float)));
  if (n_ > 0) std::memcpy(q, p_, n_ * sizeof(float));
  const std::size_t n = n_;
  release();
  p_ = q;
  n_ = n;
  cap_ = cap;
}

void ChunkedSurface::resetRoots(std::size_t n) {
  rootTris_.clear();
  smooth_.clear();
  arena_.release();  // nothing uses it now
  rootTris_.reserve(n);
  smooth_.reserve(n);
  for (std::size_t r = 0; r < n; ++r) {
    rootTris_.emplace_back(arena_.resource());
    smooth_.emplace_back(arena_.resource());
  }
}

// Both append in place (Floats::append9): the shading writes the normals into the array.
void ChunkedSurface::RootTris::add(const core::VisibleTriangle& t, const SurfaceShading& shading) {
  shading.cornerNormals(t, nrm.append9());
  float* xyz = pos.append9();
  if (shading.smoothCacheable()) {
    shading.cornerPositions(t, xyz);  // smooth cut surfaces (or the exact corners)
  } else {
    // The exact corners, as cornerPositions() gives them when it moves none.
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) xyz[3 * k + d] = static_cast<float>(t.corners[k][d]);
  }
  cell.push_back(static_cast<std::uint8_t>(t.cell));
  ids.push_back(kNoCorners);
}

namespace {

// RootTris::add and shadeAt: the normals, the positions, the winding of a folded smooth triangle.
[[gnu::always_inline]] inline void shadeInto(const core::VisibleTriangle& t,
                                             const SurfaceShading& shading, const float pos9[9],
                                             SurfaceShading::CornerMemo* const memo[3], float* xyz,
                                             float* out) {
  if (memo[0] != nullptr) {
    shading.cornerNormals(t, out, memo);
  } else {
    shading.cornerNormals(t, out);
  }
  std::memcpy(xyz, pos9, 9 * sizeof(float));
  shading.orientShown(xyz, out);
}

}  // namespace

void ChunkedSurface::RootTris::add(const core::VisibleTriangle& t, const SurfaceShading& shading,
                                   const float pos9[9], SurfaceShading::CornerMemo* const memo[3],
                                   const std::array<std::uint32_t, 3>& corners) {
  float* out = nrm.append9();
  float* xyz = pos.append9();
  shadeInto(t, shading, pos9, memo, xyz, out);
  cell.push_back(static_cast<std::uint8_t>(t.cell));
  ids.push_back(memo[0] != nullptr && !t.onBoundary ? corners : kNoCorners);
}

void ChunkedSurface::RootTris::shadeAt(std::size_t i, const core::VisibleTriangle& t,
                                       const SurfaceShading& shading, const float pos9[9],
                                       SurfaceShading::CornerMemo* const memo[3]) {
  shadeInto(t, shading, pos9, memo, &pos[9 * i], &nrm[9 * i]);
}

ChunkedSurface::ChunkedSurface(vtkRenderer* renderer) : renderer_(renderer) {}

ChunkedSurface::~ChunkedSurface() = default;

void ChunkedSurface::clear() {
  for (auto& c : chunks_) renderer_->RemoveActor(c.actor);
  for (auto& sp : spares_) renderer_->RemoveActor(sp.actor);
  spares_.clear();
  chunks_.clear();
  chunkOfRoot_.clear();
  resetRoots(0);
  rootBox_.clear();
  rootGrid_.clear();
  rootStamp_.clear();
  maxGuard_ = 0.0;
  smoothProjections_ = 0;
  counts_ = {};
}

ChunkedSurface::Chunk& ChunkedSurface::addChunk() {
  Chunk c;
  if (!spares_.empty()) {
    // Made ahead by makeSpares: adding an actor to a renderer with a thousand props costs a
    // linear search of its collection, too slow for a split during an erosion step.
    c.mapper = std::move(spares_.back().mapper);
    c.actor = std::move(spares_.back().actor);
    spares_.pop_back();
    c.actor->VisibilityOn();
    c.actor->PickableOn();
  } else {
    c.mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    c.mapper->ScalarVisibilityOff();
    c.actor = vtkSmartPointer<vtkActor>::New();
    c.actor->SetMapper(c.mapper);
    styleBone(c.actor);
    renderer_->AddActor(c.actor);
  }
  chunks_.push_back(std::move(c));
  return chunks_.back();
}

void ChunkedSurface::makeSpares(std::size_t count) {
  while (spares_.size() < count) {
    Spare sp;
    sp.mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    sp.mapper->ScalarVisibilityOff();
    sp.actor = vtkSmartPointer<vtkActor>::New();
    sp.actor->SetMapper(sp.mapper);
    sp.actor->VisibilityOff();
    sp.actor->PickableOff();
    styleBone(sp.actor);
    renderer_->AddActor(sp.actor);
    spares_.push_back(std::move(sp));
  }
}

void ChunkedSurface::extract(const core::HierarchicalMesh& mesh, std::uint32_t r,
                             std::uint64_t cells, const SurfaceShading& shading) {
  RootTris& rt = rootTris_[r];
  if (cells == core::kAllRenderCells) {
    rt.clear();
  } else {
    rt.drop(cells);
  }
  struct CacheSink final : core::VisibleTriangleSink {
    ChunkedSurface* self;
    const SurfaceShading* shading;
    RootTris* rt;
    SmoothCorners* smooth = nullptr;  // smooth cuts: the root's cached corners
    SmoothCorners* exact = nullptr;   // exact faces: the root's cut corners (exactCorners)
    std::size_t count = 0;
    void add(const core::VisibleTriangle& t) override {
      ++count;
      self->addShaded(*rt, smooth, exact, t, *shading);
    }
  };
  CacheSink sink;
  sink.self = this;
  sink.shading = &shading;
  sink.rt = &rt;
  if (shading.smoothCacheable() && r < smooth_.size()) sink.smooth = &smooth_[r];
  if (!shading.smoothCacheable() && cornerMemos_ && r < smooth_.size()) sink.exact = &smooth_[r];
  shading.beginRoot(r);
  mesh.forEachVisibleTriangle(r, cells, sink);
  counts_.shadedTriangles += sink.count;
}

void ChunkedSurface::replaceCells(std::uint32_t r, std::uint64_t cells,
                                  std::span<const core::VisibleTriangle> triangles,
                                  const SurfaceShading& shading) {
  RootTris& rt = rootTris_[r];
  if (cells == core::kAllRenderCells) {
    rt.clear();
  } else {
    rt.drop(cells);
  }
  shading.beginRoot(r);
  SmoothCorners* sc = shading.smoothCacheable() && r < smooth_.size() ? &smooth_[r] : nullptr;
  SmoothCorners* ec =
      !shading.smoothCacheable() && cornerMemos_ && r < smooth_.size() ? &smooth_[r] : nullptr;
  for (const core::VisibleTriangle& t : triangles) {
    if (!((cells >> t.cell) & 1u)) continue;  // a cell of the extraction that is not replaced
    ++counts_.shadedTriangles;
    addShaded(rt, sc, ec, t, shading);
  }
}

// The one triangle path of extract() (the mouse) and replaceCells() (a device session).
void ChunkedSurface::addShaded(RootTris& rt, SmoothCorners* smooth, SmoothCorners* exact,
                               const core::VisibleTriangle& t, const SurfaceShading& shading) {
  float pos[9];
  SurfaceShading::CornerMemo* memo[3];
  std::array<std::uint32_t, 3> ids;
  if (exact != nullptr && !t.onBoundary) {  // a cut face of the exact faces
    exactCorners(*exact, t, pos, memo, ids);
    rt.add(t, shading, pos, memo, ids);
    return;
  }
  if (smooth == nullptr) {
    rt.add(t, shading);
    return;
  }
  smoothPositions(*smooth, t, shading, pos, memo, ids);
  if (!cornerMemos_) memo[0] = nullptr;
  rt.add(t, shading, pos, memo, ids);
}

// The chunk keeps its poly data and arrays: they are resized and refilled (the corner layout
// makes the cells the identity, so only a grown tail needs new ids), which avoids creating and
// collecting VTK objects on every erosion step.
void ChunkedSurface::assemble(std::size_t idx) {
  Chunk& c = chunks_[idx];
  std::size_t nt = 0;
  for (std::uint32_t r : c.roots) nt += rootTris_[r].cell.size();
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
    const RootTris& rt = rootTris_[r];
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

// Along the longest extent of the roots' centroids, so that later strokes there (deep refinement
// under the burr) rebuild less. Recurses until the pieces are small enough or hold a single root.
void ChunkedSurface::splitIfLarge(std::size_t idx, std::size_t& rebuilt) {
  if (chunks_[idx].triangles <= kMaxChunkTriangles || chunks_[idx].roots.size() < 2) return;
  std::vector<std::uint32_t> roots = chunks_[idx].roots;
  core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::uint32_t r : roots)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], rootCentroid_[r][k]);
      hi[k] = std::max(hi[k], rootCentroid_[r][k]);
    }
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  const auto mid = roots.begin() + static_cast<std::ptrdiff_t>(roots.size() / 2);
  std::nth_element(roots.begin(), mid, roots.end(), [&](std::uint32_t a, std::uint32_t b) {
    return rootCentroid_[a][axis] < rootCentroid_[b][axis];
  });
  chunks_[idx].roots.assign(roots.begin(), mid);
  const std::size_t other = chunks_.size();
  addChunk().roots.assign(mid, roots.end());
  for (std::uint32_t r : chunks_[other].roots) chunkOfRoot_[r] = static_cast<std::uint32_t>(other);
  assemble(idx);
  assemble(other);
  rebuilt += 2;
  splitIfLarge(idx, rebuilt);
  splitIfLarge(other, rebuilt);
}

void ChunkedSurface::assembleOrSplit(std::size_t idx, std::size_t& rebuilt) {
  Chunk& c = chunks_[idx];
  std::size_t nt = 0;
  for (std::uint32_t r : c.roots) nt += rootTris_[r].cell.size();
  if (nt <= kMaxChunkTriangles || c.roots.size() < 2) {
    assemble(idx);
    return;
  }
  c.triangles = nt;  // what assemble() would set: splitIfLarge splits and assembles the halves
  splitIfLarge(idx, rebuilt);
}

std::size_t ChunkedSurface::totalTriangles() const {
  std::size_t n = 0;
  for (const auto& c : chunks_) n += c.triangles;
  return n;
}

void ChunkedSurface::assignChunks(const core::TetMesh& roots, std::size_t rootsPerChunk) {
  const std::size_t n = roots.numTets();
  resetRoots(n);
  rootCentroid_.assign(n, core::Vec3{});
  rootBox_.assign(n, {core::Vec3{1e300, 1e300, 1e300}, core::Vec3{-1e300, -1e300, -1e300}});
  maxGuard_ = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    for (std::uint32_t v : roots.tets[t]) {
      const core::Vec3 p = roots.point(v);
      for (int k = 0; k < 3; ++k) {
        rootBox_[t][0][k] = std::min(rootBox_[t][0][k], p[k]);
        rootBox_[t][1][k] = std::max(rootBox_[t][1][k], p[k]);
      }
    }
  }
  rootCell_ = 1e-6;
  for (const auto& b : rootBox_)
    for (int k = 0; k < 3; ++k) rootCell_ = std::max(rootCell_, b[1][k] - b[0][k]);
  rootGrid_.clear();
  for (std::uint32_t t = 0; t < n; ++t) {
    long long c0[3], c1[3];
    for (int d = 0; d < 3; ++d) {
      c0[d] = static_cast<long long>(std::floor(rootBox_[t][0][d] / rootCell_));
      c1[d] = static_cast<long long>(std::floor(rootBox_[t][1][d] / rootCell_));
    }
    for (long long i = c0[0]; i <= c1[0]; ++i)
      for (long long j = c0[1]; j <= c1[1]; ++j)
        for (long long k = c0[2]; k <= c1[2]; ++k) rootGrid_[rootGridKey(i, j, k)].push_back(t);
  }
  rootStamp_.assign(n, 0);
  stamp_ = 0;
  std::vector<core::Vec3>& centroid = rootCentroid_;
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
  const double target = rootsPerChunk == 0 ? std::max({1.0, nd / 32.0, std::min(nd, 16.0)})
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
    count[k] = ext[k] > 1e-12 ? std::max(1, static_cast<int>(std::ceil(ext[k] / cell - 1e-6))) : 1;
  std::unordered_map<long long, std::size_t> cellToChunk;
  chunkOfRoot_.assign(n, 0);
  for (std::size_t t = 0; t < n; ++t) {
    long long idx = 0;
    for (int k = 0; k < 3; ++k) {
      int i = ext[k] > 1e-12 ? static_cast<int>((centroid[t][k] - lo[k]) / ext[k] * count[k]) : 0;
      i = std::clamp(i, 0, count[k] - 1);
      idx = idx * count[k] + i;
    }
    auto [it, inserted] = cellToChunk.try_emplace(idx, chunks_.size());
    if (inserted) addChunk();
    chunks_[it->second].roots.push_back(static_cast<std::uint32_t>(t));
    chunkOfRoot_[t] = static_cast<std::uint32_t>(it->second);
  }
}

void ChunkedSurface::setStatic(vtkPolyData* surface, std::size_t triangles) {
  Chunk& c = addChunk();
  c.triangles = triangles;
  c.mapper->SetInputData(surface);
}

std::array<double, 6> ChunkedSurface::bounds() const {
  std::array<double, 6> b{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  bool any = false;
  for (const auto& c : chunks_) {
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

std::vector<vtkProp*> ChunkedSurface::props() const {
  std::vector<vtkProp*> props;
  for (const auto& c : chunks_) props.push_back(c.actor);
  return props;
}

}  // namespace tetdrill::render
