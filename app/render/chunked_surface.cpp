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

long long gridKey(long long i, long long j, long long k) {
  constexpr long long kOff = 1LL << 20;
  return ((i + kOff) << 42) ^ ((j + kOff) << 21) ^ (k + kOff);
}

}  // namespace

// Three independent multiplies (not a chain of mixers: this runs for every corner of every
// re-extracted triangle) and one xor-shift-multiply; the high half is kept, which depends on every
// bit of the coordinates (their low mantissa bits are mostly zero).
// Inlined into smoothPositions (called for every corner of every re-extracted triangle).
[[gnu::always_inline]] inline std::uint32_t ChunkedSurface::cornerHash(const core::Vec3& p) {
  const double c[3] = {p[0] + 0.0, p[1] + 0.0, p[2] + 0.0};
  std::uint64_t h[3];
  std::memcpy(h, c, sizeof h);
  std::uint64_t u =
      h[0] * 0x9E3779B97F4A7C15ull + h[1] * 0xC2B2AE3D27D4EB4Full + h[2] * 0x165667B19E3779F9ull;
  u ^= u >> 29;
  u *= 0xBF58476D1CE4E5B9ull;
  return static_cast<std::uint32_t>(u >> 32);
}

[[gnu::always_inline]] inline ChunkedSurface::SmoothCorner* ChunkedSurface::SmoothCorners::find(
    const core::Vec3& p, std::uint32_t h) {
  if (index.empty()) return nullptr;
  const std::size_t mask = index.size() - 1;
  for (std::size_t i = h & mask; index[i] != 0; i = (i + 1) & mask) {
    if (static_cast<std::uint32_t>(index[i] >> 32) != h) continue;
    SmoothCorner& c = entries[static_cast<std::uint32_t>(index[i]) - 1];
    if (c.p[0] == p[0] && c.p[1] == p[1] && c.p[2] == p[2]) return &c;
  }
  return nullptr;
}

ChunkedSurface::SmoothCorner& ChunkedSurface::SmoothCorners::add(const core::Vec3& p,
                                                                 std::uint32_t h) {
  if (2 * (entries.size() + 1) > index.size()) growIndex();
  const std::size_t mask = index.size() - 1;
  std::size_t i = h & mask;
  while (index[i] != 0) i = (i + 1) & mask;
  index[i] = (std::uint64_t{h} << 32) | (entries.size() + 1);
  entries.emplace_back();
  entries.back().p = p;
  return entries.back();
}

void ChunkedSurface::SmoothCorners::growIndex() {
  std::vector<std::uint64_t> old;
  old.swap(index);
  // Four times larger: a root near the burr gains corners on every step, and each growth
  // rehashes every slot and moves every entry (at most half and at least an eighth full).
  index.assign(std::max<std::size_t>(64, 4 * old.size()), 0);
  const std::size_t mask = index.size() - 1;
  for (const std::uint64_t v : old) {
    if (v == 0) continue;
    std::size_t i = static_cast<std::uint32_t>(v >> 32) & mask;
    while (index[i] != 0) i = (i + 1) & mask;
    index[i] = v;
  }
  if (entries.capacity() < index.size() / 2) entries.reserve(index.size() / 2);
}

void ChunkedSurface::SmoothCorners::remove(std::size_t k) {
  const std::size_t mask = index.size() - 1;
  // The index slot of entry k, then backward-shift deletion: later slots of the probe chain
  // move up.
  auto slotOf = [&](std::size_t e) {
    const std::uint32_t h = cornerHash(entries[e].p);
    std::size_t i = h & mask;
    while (static_cast<std::uint32_t>(index[i]) != e + 1) i = (i + 1) & mask;
    return i;
  };
  std::size_t hole = slotOf(k);
  for (std::size_t j = (hole + 1) & mask; index[j] != 0; j = (j + 1) & mask) {
    const std::size_t home = static_cast<std::uint32_t>(index[j] >> 32) & mask;
    if (((j - home) & mask) >= ((j - hole) & mask)) {
      index[hole] = index[j];
      hole = j;
    }
  }
  index[hole] = 0;
  const std::size_t last = entries.size() - 1;
  if (k != last) {
    const std::size_t i = slotOf(last);
    index[i] = (index[i] & ~std::uint64_t{0xFFFFFFFFu}) | (k + 1);
    entries[k] = entries[last];
  }
  entries.pop_back();
}

void ChunkedSurface::RootTris::clear() {
  pos.clear();
  nrm.clear();
  cell.clear();
}

void ChunkedSurface::RootTris::drop(std::uint64_t cells) {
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

void ChunkedSurface::RootTris::add(const core::VisibleTriangle& t, const SurfaceShading& shading) {
  float out[9];
  shading.cornerNormals(t, out);
  const std::size_t at = pos.size();
  pos.resize(at + 9);
  nrm.resize(at + 9);
  shading.cornerPositions(t, &pos[at]);  // smooth cut surfaces, or the exact corners
  std::memcpy(&nrm[at], out, sizeof out);
  cell.push_back(static_cast<std::uint8_t>(t.cell));
}

void ChunkedSurface::RootTris::add(const core::VisibleTriangle& t, const SurfaceShading& shading,
                                   const float pos9[9]) {
  float out[9];
  shading.cornerNormals(t, out);
  pos.insert(pos.end(), pos9, pos9 + 9);
  nrm.insert(nrm.end(), out, out + 9);
  cell.push_back(static_cast<std::uint8_t>(t.cell));
}

ChunkedSurface::ChunkedSurface(vtkRenderer* renderer) : renderer_(renderer) {}

ChunkedSurface::~ChunkedSurface() = default;

void ChunkedSurface::clear() {
  for (auto& c : chunks_) renderer_->RemoveActor(c.actor);
  for (auto& sp : spares_) renderer_->RemoveActor(sp.actor);
  spares_.clear();
  chunks_.clear();
  chunkOfRoot_.clear();
  rootTris_.clear();
  smooth_.clear();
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
    std::size_t count = 0;
    void add(const core::VisibleTriangle& t) override {
      ++count;
      if (!smooth) {
        rt->add(t, *shading);
        return;
      }
      float pos[9];
      self->smoothPositions(*smooth, t, *shading, pos);
      rt->add(t, *shading, pos);
    }
  };
  CacheSink sink;
  sink.self = this;
  sink.shading = &shading;
  sink.rt = &rt;
  if (shading.smoothCacheable() && r < smooth_.size()) sink.smooth = &smooth_[r];
  shading.beginRoot(r);
  mesh.forEachVisibleTriangle(r, cells, sink);
  counts_.shadedTriangles += sink.count;
}

// The one smooth-corner path of extract() (the mouse) and replaceCells() (a device session).
void ChunkedSurface::smoothPositions(SmoothCorners& sc, const core::VisibleTriangle& t,
                                     const SurfaceShading& shading, float pos[9]) {
  counts_.cornerLookups += 3;
  for (int k = 0; k < 3; ++k) {
    const core::Vec3& p = t.corners[k];
    const std::uint32_t h = cornerHash(p);
    SmoothCorner* c = sc.find(p, h);
    if (c == nullptr) {
      double guard = 0.0;
      const core::Vec3 m = shading.smoothCorner(t, k, guard);
      ++smoothProjections_;
      c = &sc.add(p, h);
      c->simplex = SurfaceShading::cornerSimplex(t, k);
      for (int d = 0; d < 3; ++d) c->moved[d] = static_cast<float>(m[d]);
      c->guard = guard + guardSlack_;
      c->cells = 0;
      if (std::isfinite(c->guard)) maxGuard_ = std::max(maxGuard_, c->guard);
    }
    c->cells |= std::uint64_t{1} << t.cell;
    std::memcpy(&pos[3 * k], c->moved, sizeof c->moved);
  }
}

void ChunkedSurface::invalidateSmooth(std::span<const core::Capsule> capsules,
                                      const SurfaceShading& shading,
                                      std::vector<std::uint32_t>& roots,
                                      std::vector<std::uint64_t>& cells) {
  if (capsules.empty()) return;
  constexpr std::size_t kBatch = 16;  // a long list (a late renderer catching up): in batches
  if (capsules.size() > kBatch) {
    for (std::size_t k = 0; k < capsules.size(); k += kBatch)
      invalidateSmooth(capsules.subspan(k, std::min(kBatch, capsules.size() - k)), shading, roots,
                       cells);
    return;
  }
  // A corner changes only where d_C(p) <= its guard <= maxGuard_ for one of the capsules C: their
  // boxes padded by radius + maxGuard_ hold all of them (margin for rounding in the bound). Each
  // corner is examined once against all of them (a GUI frame brings several).
  constexpr double kMargin = 1e-9;
  core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const core::Capsule& capsule : capsules) {
    const double pad = capsule.radius + maxGuard_ + kMargin;
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], std::min(capsule.a[d], capsule.b[d]) - pad);
      hi[d] = std::max(hi[d], std::max(capsule.a[d], capsule.b[d]) + pad);
    }
  }
  std::vector<std::uint32_t> near;
  ++stamp_;
  long long c0[3], c1[3];
  for (int d = 0; d < 3; ++d) {
    c0[d] = static_cast<long long>(std::floor(lo[d] / rootCell_));
    c1[d] = static_cast<long long>(std::floor(hi[d] / rootCell_));
  }
  for (long long i = c0[0]; i <= c1[0]; ++i)
    for (long long j = c0[1]; j <= c1[1]; ++j)
      for (long long k = c0[2]; k <= c1[2]; ++k) {
        const auto it = rootGrid_.find(gridKey(i, j, k));
        if (it == rootGrid_.end()) continue;
        for (const std::uint32_t r : it->second) {
          if (rootStamp_[r] == stamp_) continue;
          rootStamp_[r] = stamp_;
          near.push_back(r);
        }
      }
  std::sort(near.begin(), near.end());
  for (const std::uint32_t r : near) {
    SmoothCorners& sc = smooth_[r];
    if (sc.entries.empty()) continue;
    const auto& box = rootBox_[r];
    bool apart = false;
    for (int d = 0; d < 3; ++d) apart = apart || box[1][d] < lo[d] || box[0][d] > hi[d];
    if (apart) continue;
    std::uint64_t mask = 0;
    std::size_t dropped = 0;
    for (std::size_t i = 0; i < sc.entries.size();) {
      SmoothCorner& c = sc.entries[i];
      bool inBox = c.guard > -1e300;
      for (int d = 0; d < 3 && inBox; ++d) inBox = !(c.p[d] < lo[d] || c.p[d] > hi[d]);
      double dc = 1e300;  // the least signed distance of the capsules
      for (std::size_t k = 0; inBox && k < capsules.size(); ++k)
        dc = std::min(dc, core::SmoothProjector::capsuleDistance(c.p, capsules[k]));
      if (!inBox || dc > c.guard + kMargin) {
        ++i;
        continue;
      }
      if (dc > 0.0) {
        // Outside the capsules, within its guard: projected again here (the shading has every
        // capsule of this update). Where the shown position stays the same bit for bit, only the
        // guard changes and no cell is shaded again.
        double guard = 0.0;
        const core::Vec3 mv = shading.smoothPoint(r, c.p, c.simplex, guard);
        ++smoothProjections_;
        ++counts_.projectedInPlace;
        c.guard = guard + guardSlack_;
        if (std::isfinite(c.guard)) maxGuard_ = std::max(maxGuard_, c.guard);
        float moved[3];
        for (int d = 0; d < 3; ++d) moved[d] = static_cast<float>(mv[d]);
        ++i;
        if (std::memcmp(moved, c.moved, sizeof moved) == 0) continue;
        std::memcpy(c.moved, moved, sizeof moved);
        ++counts_.movedInPlace;
        mask |= c.cells;
        ++dropped;
        continue;
      }
      // Inside one: mostly material it removes, so not projected now. Dropped; its cells
      // are shaded again, and it is projected there if it is still on the surface. The last
      // entry moves into slot i and is examined next.
      mask |= c.cells;
      ++dropped;
      ++counts_.droppedInside;
      sc.remove(i);
    }
    if (dropped == 0) continue;
    // A shallow leaf's triangles carry the first cell it covers (core::kRenderCellDepth): with
    // the first cell of each group and cell 0 they are dropped whenever the leaf is re-visited.
    for (int g = 0; g < 8; ++g) {
      if ((mask >> (8 * g)) & 0xFFu) mask |= std::uint64_t{1} << (8 * g);
    }
    roots.push_back(r);
    cells.push_back(mask | 1u);
  }
}

void ChunkedSurface::clearSmoothCache() {
  for (SmoothCorners& sc : smooth_) sc = SmoothCorners{};
  maxGuard_ = 0.0;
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
  for (const core::VisibleTriangle& t : triangles) {
    if (!((cells >> t.cell) & 1u)) continue;  // a cell of the extraction that is not replaced
    ++counts_.shadedTriangles;
    if (sc == nullptr) {
      rt.add(t, shading);
      continue;
    }
    float pos[9];
    smoothPositions(*sc, t, shading, pos);
    rt.add(t, shading, pos);
  }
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

std::size_t ChunkedSurface::totalTriangles() const {
  std::size_t n = 0;
  for (const auto& c : chunks_) n += c.triangles;
  return n;
}

void ChunkedSurface::assignChunks(const core::TetMesh& roots, std::size_t rootsPerChunk) {
  const std::size_t n = roots.numTets();
  rootTris_.assign(n, RootTris{});
  rootCentroid_.assign(n, core::Vec3{});
  smooth_.assign(n, SmoothCorners{});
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
        for (long long k = c0[2]; k <= c1[2]; ++k) rootGrid_[gridKey(i, j, k)].push_back(t);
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
