// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to tetdrill_render (BoneScene): the visible surface as spatial chunks of root tets, one
// VTK actor per chunk, assembled from a per-root cache of shaded triangles.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <memory_resource>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "surface_arena.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/surface_shading.h"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkSmartPointer.h>

class vtkActor;
class vtkPolyData;
class vtkPolyDataMapper;
class vtkProp;
class vtkRenderer;

namespace tetdrill::render {

/// The surface actors of a BoneScene. Every root keeps its shaded triangles (3 corners x position
/// and normal, float, as the mapper takes them) tagged with their render cell. An erosion step
/// re-extracts only the flagged cells of the changed roots (StepResult::changedCells) and the
/// chunks holding them are re-assembled by copying: the per-step cost follows the changed part of
/// the surface, not the size of the roots or chunks. Normals come from SurfaceShading, a function
/// of each triangle alone, so no neighbourhood is needed.
class ChunkedSurface {
 public:
  /// Chunks add their actors to `renderer`, which must outlive the surface.
  explicit ChunkedSurface(vtkRenderer* renderer);
  ~ChunkedSurface();
  ChunkedSurface(const ChunkedSurface&) = delete;
  ChunkedSurface& operator=(const ChunkedSurface&) = delete;

  /// Removes every chunk (and the spare actors) and forgets the roots.
  void clear();
  /// Groups the roots of `roots` into spatial cells of their centroids, about rootsPerChunk
  /// roots per cell (0: about 32, and at least min(roots, 16) chunks), and gives every root an
  /// empty triangle cache. Call after clear().
  void assignChunks(const core::TetMesh& roots, std::size_t rootsPerChunk);
  /// Number of roots with a triangle cache (0 for a static surface).
  [[nodiscard]] std::size_t rootCount() const { return rootTris_.size(); }
  /// Number of roots with a chunk (0 for a static surface).
  [[nodiscard]] std::size_t chunkedRootCount() const { return chunkOfRoot_.size(); }
  /// The chunk holding root r (r < chunkedRootCount()).
  [[nodiscard]] std::uint32_t chunkOf(std::uint32_t r) const { return chunkOfRoot_[r]; }
  [[nodiscard]] std::size_t chunkCount() const { return chunks_.size(); }

  /// Re-extracts the cells `cells` of root r from the mesh (core::kAllRenderCells: all of it),
  /// shaded by `shading`. The chunk is not re-assembled.
  void extract(const core::HierarchicalMesh& mesh, std::uint32_t r, std::uint64_t cells,
               const SurfaceShading& shading);
  /// Replaces root r's triangles in the render cells `cells` with those of `triangles` in
  /// them (an extraction made elsewhere, as forEachVisibleTriangle gives them: exact corners and
  /// barycentrics; it may hold more cells), shaded as extract() shades them (smooth corners
  /// through the same cache), without reading the mesh. `cells` must hold the first cell of each
  /// group it touches and cell 0 (see invalidateSmooth). The chunk is not re-assembled.
  void replaceCells(std::uint32_t r, std::uint64_t cells,
                    std::span<const core::VisibleTriangle> triangles,
                    const SurfaceShading& shading);
  /// Gives chunk `idx` the poly data of its roots' cached triangles.
  void assemble(std::size_t idx);
  /// Halves chunk `idx` while it holds more than kMaxChunkTriangles (counting the chunks
  /// re-assembled in `rebuilt`).
  void splitIfLarge(std::size_t idx, std::size_t& rebuilt);
  /// assemble(idx), then splitIfLarge(idx, rebuilt), without the assembly of the whole chunk
  /// that a split replaces (its two halves are assembled instead): the same chunks.
  void assembleOrSplit(std::size_t idx, std::size_t& rebuilt);
  /// Keeps `count` hidden actors in the renderer for the chunks that splits create while
  /// drilling (adding an actor to a renderer with a thousand props is a linear search).
  void makeSpares(std::size_t count);
  /// Shows a fixed poly data (with normals) as one chunk of no roots. Call after clear().
  void setStatic(vtkPolyData* surface, std::size_t triangles);

  /// Smooth cut surfaces (issue 16): extract() and replaceCells() cache, per root, the smooth
  /// position of every corner they shade (SurfaceShading::smoothCorner) with its guard and the
  /// render cells of the triangles that used it, and reuse it at the next extraction. New
  /// capsules change only the corners whose guard one passes: this projects those again (call
  /// after SurfaceShading::addCapsule, with that shading) and, for those whose shown position
  /// changed, appends their roots and cells (to shade again). The result equals a from-scratch
  /// extraction bit for bit (tests/app/test_render.cpp). Exact faces: the cache holds the cut
  /// faces' corners (exactCorners) and only their capsule normals are brought up to date (a
  /// corner inside a new capsule is dropped, its cells shaded again), so that the exact faces
  /// too equal a from-scratch extraction (tests/app/test_smooth_normals.cpp).
  ///
  /// A corner whose capsule normal changed, or whose shown position moved, while the triangles
  /// around it stay (no original-surface triangle uses it, none of its cells is re-extracted:
  /// neither the cells already in `roots`/`cells` when called, nor those this call appends) is
  /// not a reason to re-extract: the cut triangles using it are shaded again in place, each from
  /// its corners' cache entries as extract() would shade it (same bits), and their chunks are
  /// appended to `dirtyChunks` (to assemble).
  void invalidateSmooth(std::span<const core::Capsule> capsules, const SurfaceShading& shading,
                        std::vector<std::uint32_t>& roots, std::vector<std::uint64_t>& cells,
                        std::vector<std::uint32_t>& dirtyChunks);
  /// The rim of the smooth cut (SurfaceShading::RimPoint): the corners that joined the rim since
  /// the last call (a cut face used them in extract() or replaceCells()) are projected again in
  /// every root whose cache holds them, whatever the guard, and the triangles showing them get
  /// the new position in place (normals do not depend on it); the chunks of those roots are
  /// appended to `dirtyChunks` (to assemble). Call after the extractions of an update.
  void updateRim(const SurfaceShading& shading, std::vector<std::uint32_t>& dirtyChunks);
  /// Forgets every cached smooth corner (capsules removed, smooth cuts switched, new mesh).
  void clearSmoothCache();
  /// Corners projected (cache misses) since the surface was set up (for benchmarks and tests).
  [[nodiscard]] std::size_t smoothProjections() const { return smoothProjections_; }
  /// Work counts since the surface was set up (BoneScene::workCounts).
  [[nodiscard]] SurfaceWorkCounts workCounts() const {
    SurfaceWorkCounts w = counts_;
    w.projections = smoothProjections_;
    return w;
  }
  /// For tests: every guard cached from now on is shifted by `mm` (negative: too small, so the
  /// cache goes stale and must differ from a from-scratch extraction).
  void setGuardSlack(double mm) { guardSlack_ = mm; }
  /// For tests: false shades every smooth triangle without the cached corners' memos
  /// (SurfaceShading::CornerMemo), as the exact faces are shaded; the same result bit for bit.
  void setCornerMemos(bool on) { cornerMemos_ = on; }
  /// For tests and benchmarks: false re-extracts the cells of every corner whose normal or
  /// position a new capsule changed (invalidateSmooth), as before the in-place shading; the same
  /// result bit for bit.
  void setReshadeInPlace(bool on) { reshadeInPlace_ = on; }

  /// Triangles of all chunks.
  [[nodiscard]] std::size_t totalTriangles() const;
  /// Bounds of the chunks' poly data (xmin,xmax,ymin,ymax,zmin,zmax); all zero when empty.
  [[nodiscard]] std::array<double, 6> bounds() const;
  /// The chunks' actors.
  [[nodiscard]] std::vector<vtkProp*> props() const;

 private:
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
  /// Hidden actors kept in the renderer for chunks that splits create while drilling.
  struct Spare {
    vtkSmartPointer<vtkPolyDataMapper> mapper;
    vtkSmartPointer<vtkActor> actor;
  };
  /// A growing float array that appends a triangle's 9 values in place: no zero-filling (as
  /// std::vector::resize would) and no out-of-line copy call per triangle (as insert makes).
  /// Shrinking keeps the storage; growth doubles it.
  /// Its storage comes from the surface's arena (surface_arena.h).
  class Floats {
   public:
    explicit Floats(std::pmr::memory_resource* mr) : mr_(mr) {}
    Floats(Floats&& o) noexcept : mr_(o.mr_), p_(o.p_), n_(o.n_), cap_(o.cap_) {
      o.p_ = nullptr;
      o.n_ = o.cap_ = 0;
    }
    Floats& operator=(Floats&& o) noexcept {
      if (this != &o) {
        release();
        mr_ = o.mr_;
        p_ = o.p_;
        n_ = o.n_;
        cap_ = o.cap_;
        o.p_ = nullptr;
        o.n_ = o.cap_ = 0;
      }
      return *this;
    }
    Floats(const Floats&) = delete;
    Floats& operator=(const Floats&) = delete;
    ~Floats() { release(); }
    [[nodiscard]] std::size_t size() const { return n_; }
    [[nodiscard]] float* data() { return p_; }
    [[nodiscard]] const float* data() const { return p_; }
    float& operator[](std::size_t i) { return p_[i]; }
    const float& operator[](std::size_t i) const { return p_[i]; }
    void clear() { n_ = 0; }
    /// Keeps the first m values (m <= size()).
    void shrink(std::size_t m) { n_ = m; }
    /// Appends 9 values, returned for the caller to write (valid until the next append).
    float* append9() {
      if (n_ + 9 > cap_) grow();
      float* q = p_ + n_;
      n_ += 9;
      return q;
    }

   private:
    void grow();
    void release() {
      if (p_ != nullptr) mr_->deallocate(p_, cap_ * sizeof(float), alignof(float));
      p_ = nullptr;
    }
    std::pmr::memory_resource* mr_;
    float* p_ = nullptr;  ///< [0, n_) written, cap_ allocated
    std::size_t n_ = 0, cap_ = 0;
  };
  /// One root's shaded triangles.
  struct RootTris {
    explicit RootTris(std::pmr::memory_resource* mr) : pos(mr), nrm(mr), cell(mr), ids(mr) {}
    Floats pos;  ///< 9 per triangle
    Floats nrm;  ///< 9 per triangle
    std::pmr::vector<std::uint8_t> cell;
    /// Per triangle: its corners' entries in the root's SmoothCorners, in extraction order, for a
    /// cut triangle shaded with memos (kNoCorners[0] otherwise): what shading it again in place
    /// needs (ChunkedSurface::reshade).
    std::pmr::vector<std::array<std::uint32_t, 3>> ids;
    void clear();
    /// Drops the triangles of the cells in `cells`.
    void drop(std::uint64_t cells);
    /// Shades `t` and appends it.
    void add(const core::VisibleTriangle& t, const SurfaceShading& shading);
    /// The same with the corner positions given (9 values) and the corners' memos (none when
    /// memo[0] is null).
    void add(const core::VisibleTriangle& t, const SurfaceShading& shading, const float pos9[9],
             SurfaceShading::CornerMemo* const memo[3],
             const std::array<std::uint32_t, 3>& corners = kNoCorners);
    /// Shades triangle i again: `t` with the corner positions given, as add() shades it.
    void shadeAt(std::size_t i, const core::VisibleTriangle& t, const SurfaceShading& shading,
                 const float pos9[9], SurfaceShading::CornerMemo* const memo[3]);
  };
  static constexpr std::array<std::uint32_t, 3> kNoCorners{0xFFFFFFFFu, 0xFFFFFFFFu, 0xFFFFFFFFu};
  /// One smooth corner of a root (invalidateSmooth): its exact position (the key), shown
  /// position, guard, the render cells of the triangles that used it, and what the shading
  /// keeps of it (its capsule normal; memo.simplex: SurfaceShading::cornerSimplex).
  struct SmoothCorner {
    core::Vec3 p{};
    double guard = 0.0;
    std::uint64_t cells = 0;  ///< render cells of the triangles that used it
    float moved[3] = {0.0f, 0.0f, 0.0f};
    // In the first cache line with p (invalidateSmooth reads these of every entry it scans).
    std::uint32_t reshade = 0;  ///< reshadeStamp_ of the invalidateSmooth() that changed it
    bool boundary = false;      ///< an original-surface triangle used it (never shaded in place)
    bool cut = false;           ///< a cut triangle used it (its memo holds a capsule normal)
    bool dead = false;          ///< removed: the slot waits in SmoothCorners::free
    SurfaceShading::CornerMemo memo;
  };
  /// One root's smooth corners: an array (appended in extraction order, so the corners of one
  /// extraction share cache lines; a removed entry leaves a dead slot that the next added corner
  /// takes, so that an entry never moves and triangles can name their corners) and an open
  /// addressing index over it (linear probing, at most half full). An index slot holds the low 32
  /// bits of the key's hash and the entry + 1 (0: empty), so probing and growing never touch the
  /// entries and growing copies 8 bytes per slot.
  struct SmoothCorners {
    explicit SmoothCorners(std::pmr::memory_resource* mr) : entries(mr), free(mr), index(mr) {}
    std::pmr::vector<SmoothCorner> entries;
    std::pmr::vector<std::uint32_t> free;  ///< dead entries, reused by add()
    std::pmr::vector<std::uint64_t> index;
    /// The entry of p (hash h = cornerHash(p)), or nullptr.
    [[nodiscard]] inline SmoothCorner* find(const core::Vec3& p, std::uint32_t h);
    /// Appends an entry for p (not present; hash h) and returns it.
    SmoothCorner& add(const core::Vec3& p, std::uint32_t h);
    /// Removes entry k (its slot is dead until add() reuses it).
    void remove(std::size_t k);
    /// Room for k more entries: add() then grows neither the index nor the entries (pointers to
    /// entries stay valid).
    void makeRoom(std::size_t k);
    void growIndex();
  };

  /// Key of cell (i, j, k) of the root grid (rootGrid_).
  static long long rootGridKey(long long i, long long j, long long k) {
    constexpr long long kOff = 1LL << 20;
    return ((i + kOff) << 42) ^ ((j + kOff) << 21) ^ (k + kOff);
  }
  /// Hash of an exact corner position (-0.0 as +0.0), as the smooth corner index keeps it.
  static inline std::uint32_t cornerHash(const core::Vec3& p);
  Chunk& addChunk();
  /// The smooth positions of t's corners (9 values) from root r's cache `sc`, projected and
  /// cached on a miss, and their memos (valid until the next call).
  /// Exact faces: the exact positions of t's corners (9 values) and their memos from root r's
  /// cache `sc` (its cut corners, added on a miss; guard 0, never projected), so that
  /// invalidateSmooth() finds the corners whose capsule normal a new capsule changes.
  /// Both give the corners' entries in `ids`.
  void exactCorners(SmoothCorners& sc, const core::VisibleTriangle& t, float pos[9],
                    SurfaceShading::CornerMemo* memo[3], std::array<std::uint32_t, 3>& ids);
  void smoothPositions(SmoothCorners& sc, const core::VisibleTriangle& t,
                       const SurfaceShading& shading, float pos[9],
                       SurfaceShading::CornerMemo* memo[3], std::array<std::uint32_t, 3>& ids);
  /// Shades `t` into rt: smooth corners through the root's cache `smooth`, or the exact faces'
  /// cut corners through `exact` (nullptr: not cached).
  void addShaded(RootTris& rt, SmoothCorners* smooth, SmoothCorners* exact,
                 const core::VisibleTriangle& t, const SurfaceShading& shading);
  /// invalidateSmooth() for at most kBatch capsules; the roots whose corners are to be shaded
  /// again in place are appended to reshadeRoots_ with their cells.
  void invalidateBatch(std::span<const core::Capsule> capsules, const SurfaceShading& shading,
                       std::vector<std::uint32_t>& roots, std::vector<std::uint64_t>& cells);
  /// Shades again, in place, the cut triangles of root r in the cells `cells` that use a corner
  /// marked with the current reshadeStamp_; returns how many.
  std::size_t reshade(std::uint32_t r, std::uint64_t cells, const SurfaceShading& shading);

  /// Resets rootTris_ and smooth_ to `n` empty roots each (their memory from arena_).
  void resetRoots(std::size_t n);

  vtkRenderer* renderer_;
  SurfaceArena arena_;  ///< before the containers that use it (destroyed after them)
  std::vector<Chunk> chunks_;
  std::vector<Spare> spares_;
  std::vector<RootTris> rootTris_;
  std::vector<std::uint32_t> chunkOfRoot_;
  std::vector<core::Vec3> rootCentroid_;
  // Smooth cut cache (invalidateSmooth): per root, and the roots' bounding boxes (lo, hi).
  std::vector<SmoothCorners> smooth_;
  std::vector<std::array<core::Vec3, 2>> rootBox_;
  double maxGuard_ = 0.0;  ///< largest finite guard cached
  /// Uniform grid over the root boxes (cell: the largest box extent), for invalidateSmooth.
  std::unordered_map<long long, std::vector<std::uint32_t>> rootGrid_;
  double rootCell_ = 1.0;
  std::vector<std::uint32_t> rootStamp_;
  std::uint32_t stamp_ = 0;
  std::size_t smoothProjections_ = 0;
  SurfaceWorkCounts counts_;  ///< projections: smoothProjections_
  double guardSlack_ = 0.0;
  bool cornerMemos_ = true;
  bool reshadeInPlace_ = true;
  std::uint32_t reshadeStamp_ = 0;  ///< per invalidateSmooth() call (SmoothCorner::reshade)
  std::vector<std::pair<std::uint32_t, std::uint64_t>> reshadeRoots_;  ///< (root, cells)
};

}  // namespace tetdrill::render
