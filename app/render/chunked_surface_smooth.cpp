// SPDX-License-Identifier: AGPL-3.0-or-later
// ChunkedSurface, part 2: the per-root cache of smooth cut corners (issue 16): its index, the
// corner path of extract() and replaceCells(), and the invalidation by new capsules. Part 1
// (chunked_surface.cpp): extraction, chunks and their assembly.
#include "chunked_surface.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "tetdrill/render/rim_points.h"

namespace tetdrill::render {

// Inlined into smoothPositions (called for every corner of every re-extracted triangle).
[[gnu::always_inline]] inline std::uint32_t ChunkedSurface::cornerHash(const core::Vec3& p) {
  return latticePointHash(p);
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
  std::size_t e = entries.size();
  if (free.empty()) {
    entries.emplace_back();
  } else {
    e = free.back();
    free.pop_back();
    entries[e] = SmoothCorner{};
  }
  index[i] = (std::uint64_t{h} << 32) | (e + 1);
  entries[e].p = p;
  return entries[e];
}

void ChunkedSurface::SmoothCorners::growIndex() {
  std::pmr::vector<std::uint64_t> old(index.get_allocator());
  old.swap(index);
  // Four times larger: a root near the burr gains corners on every step, and each growth
  // rehashes every slot (at most half and at least an eighth full). Small at first: most roots
  // of a mesh hold a few corners (16 slots: 128 bytes).
  index.assign(std::max<std::size_t>(16, 4 * old.size()), 0);
  const std::size_t mask = index.size() - 1;
  for (const std::uint64_t v : old) {
    if (v == 0) continue;
    std::size_t i = static_cast<std::uint32_t>(v >> 32) & mask;
    while (index[i] != 0) i = (i + 1) & mask;
    index[i] = v;
  }
}

void ChunkedSurface::SmoothCorners::makeRoom(std::size_t k) {
  if (2 * (entries.size() + k) > index.size()) growIndex();
  // The entries double on their own, not with the index: reserving the index's half (four times
  // larger at each growth) left 2.4 times the corners a loaded mesh has (1.2 GB for the carved
  // Philips; set_mesh_ms is mostly first touches of memory).
  if (entries.capacity() < entries.size() + k)
    entries.reserve(std::max({std::size_t{4}, 2 * entries.capacity(), entries.size() + k}));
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
  // The slot stays (an entry never moves: triangles name their corners by entry, RootTris::ids).
  entries[k].dead = true;
  entries[k].cells = 0;
  free.push_back(static_cast<std::uint32_t>(k));
}

// The one smooth-corner path of extract() (the mouse) and replaceCells() (a device session).
void ChunkedSurface::smoothPositions(SmoothCorners& sc, const core::VisibleTriangle& t,
                                     const SurfaceShading& shading, float pos[9],
                                     SurfaceShading::CornerMemo* memo[3],
                                     std::array<std::uint32_t, 3>& ids) {
  counts_.cornerLookups += 3;
  // Room for three more entries first: no miss below grows the index or the entries, so the
  // memo pointers stay valid.
  sc.makeRoom(3);
  for (int k = 0; k < 3; ++k) {
    const core::Vec3& p = t.corners[k];
    const std::uint32_t h = cornerHash(p);
    SmoothCorner* c = sc.find(p, h);
    if (c == nullptr) {
      // smoothCorner(t, k) is smoothPoint() of the corner's root, position and simplex: the
      // simplex computed once, for the memo as well.
      const std::uint8_t simplex = SurfaceShading::cornerSimplex(t, k);
      double guard = 0.0;
      const core::Vec3 m = shading.smoothPoint(t.root, p, simplex, guard);
      ++smoothProjections_;
      c = &sc.add(p, h);
      c->memo.simplex = simplex;
      for (int d = 0; d < 3; ++d) c->moved[d] = static_cast<float>(m[d]);
      c->guard = guard + guardSlack_;
      c->cells = 0;
      if (std::isfinite(c->guard)) maxGuard_ = std::max(maxGuard_, c->guard);
    }
    c->cells |= std::uint64_t{1} << t.cell;
    c->boundary = c->boundary || t.onBoundary;
    c->cut = c->cut || !t.onBoundary;
    std::memcpy(&pos[3 * k], c->moved, sizeof c->moved);
    memo[k] = &c->memo;
    ids[k] = static_cast<std::uint32_t>(c - sc.entries.data());
    // Shading without memos (a test's reference) still keeps the memo's capsule normal, as
    // cornerNormals() with memos does, for invalidateSmooth to tell which corners it changes.
    if (!cornerMemos_ && !t.onBoundary) shading.refreshMemoNormal(t.root, c->memo, p, true);
  }
}

void ChunkedSurface::exactCorners(SmoothCorners& sc, const core::VisibleTriangle& t, float pos[9],
                                  SurfaceShading::CornerMemo* memo[3],
                                  std::array<std::uint32_t, 3>& ids) {
  counts_.exactCornerLookups += 3;
  sc.makeRoom(3);  // memo pointers stay valid
  for (int k = 0; k < 3; ++k) {
    const core::Vec3& p = t.corners[k];
    const std::uint32_t h = cornerHash(p);
    SmoothCorner* c = sc.find(p, h);
    if (c == nullptr) {
      c = &sc.add(p, h);
      c->memo.simplex = SurfaceShading::cornerSimplex(t, k);
      c->cut = true;  // exactCorners sees cut triangles only
      for (int d = 0; d < 3; ++d) c->moved[d] = static_cast<float>(p[d]);
      c->guard = 0.0;  // never projected (invalidateSmooth: exact faces)
      c->cells = 0;
    }
    c->cells |= std::uint64_t{1} << t.cell;
    std::memcpy(&pos[3 * k], c->moved, sizeof c->moved);
    memo[k] = &c->memo;
    ids[k] = static_cast<std::uint32_t>(c - sc.entries.data());
  }
}

void ChunkedSurface::invalidateSmooth(std::span<const core::Capsule> capsules,
                                      const SurfaceShading& shading,
                                      std::vector<std::uint32_t>& roots,
                                      std::vector<std::uint64_t>& cells,
                                      std::vector<std::uint32_t>& dirtyChunks) {
  if (capsules.empty()) return;
  if (++reshadeStamp_ == 0) {  // 0 marks no entry: after a wrap, none may keep an old stamp
    for (SmoothCorners& sc : smooth_)
      for (SmoothCorner& c : sc.entries) c.reshade = 0;
    reshadeStamp_ = 1;
  }
  reshadeRoots_.clear();
  constexpr std::size_t kBatch = 16;  // a long list (a late renderer catching up): in batches
  for (std::size_t k = 0; k < capsules.size(); k += kBatch)
    invalidateBatch(capsules.subspan(k, std::min(kBatch, capsules.size() - k)), shading, roots,
                    cells);
  if (reshadeRoots_.empty()) return;
  // After every batch (shading a triangle brings all its corners' memos up to date, which must
  // not hide a later batch's change from refreshMemoNormal): per root, the cells to shade again
  // in place are those no extraction of this update rewrites anyway.
  std::vector<std::pair<std::uint32_t, std::uint64_t>> extracted;
  extracted.reserve(roots.size());
  for (std::size_t i = 0; i < roots.size(); ++i) extracted.emplace_back(roots[i], cells[i]);
  std::sort(extracted.begin(), extracted.end());
  std::sort(reshadeRoots_.begin(), reshadeRoots_.end());
  auto ex = extracted.begin();
  for (std::size_t i = 0; i < reshadeRoots_.size();) {
    const std::uint32_t r = reshadeRoots_[i].first;
    std::uint64_t want = 0;
    for (; i < reshadeRoots_.size() && reshadeRoots_[i].first == r; ++i)
      want |= reshadeRoots_[i].second;
    while (ex != extracted.end() && ex->first < r) ++ex;
    for (; ex != extracted.end() && ex->first == r; ++ex) want &= ~ex->second;
    if (want == 0 || r >= rootTris_.size()) continue;
    if (reshade(r, want, shading) > 0 && r < chunkOfRoot_.size())
      dirtyChunks.push_back(chunkOfRoot_[r]);
  }
}

std::size_t ChunkedSurface::reshade(std::uint32_t r, std::uint64_t cells,
                                    const SurfaceShading& shading) {
  RootTris& rt = rootTris_[r];
  SmoothCorners& sc = smooth_[r];
  shading.beginRoot(r);
  std::size_t count = 0;
  core::VisibleTriangle t;
  t.root = r;
  t.onBoundary = false;
  for (std::size_t i = 0; i < rt.cell.size(); ++i) {
    if (!((cells >> rt.cell[i]) & 1u)) continue;
    const std::array<std::uint32_t, 3>& id = rt.ids[i];
    if (id[0] == kNoCorners[0]) continue;  // an original-surface triangle, or shaded without memos
    SmoothCorner* c[3] = {&sc.entries[id[0]], &sc.entries[id[1]], &sc.entries[id[2]]};
    if (c[0]->reshade != reshadeStamp_ && c[1]->reshade != reshadeStamp_ &&
        c[2]->reshade != reshadeStamp_)
      continue;
    // A cell that a device session's entries did not carry (BoneScene's stale cells) may keep
    // a triangle whose corner was dropped: it stays as it is.
    if (c[0]->dead || c[1]->dead || c[2]->dead) continue;
    // The triangle as the extraction gave it (corners in its order; a cut triangle's shading
    // reads no barycentrics), its corners from the cache (shown positions: smoothPositions' or
    // exactCorners'): extract()'s result bit for bit.
    float pos[9];
    SurfaceShading::CornerMemo* memo[3];
    for (int k = 0; k < 3; ++k) {
      t.corners[k] = c[k]->p;
      std::memcpy(&pos[3 * k], c[k]->moved, sizeof c[k]->moved);
      memo[k] = &c[k]->memo;
    }
    t.cell = rt.cell[i];
    rt.shadeAt(i, t, shading, pos, memo);
    ++count;
  }
  counts_.reshadedInPlace += count;
  return count;
}

void ChunkedSurface::invalidateBatch(std::span<const core::Capsule> capsules,
                                     const SurfaceShading& shading,
                                     std::vector<std::uint32_t>& roots,
                                     std::vector<std::uint64_t>& cells) {
  // A corner changes only where d_C(p) <= its guard <= maxGuard_ for one of the capsules C: their
  // boxes padded by radius + maxGuard_ hold all of them (margin for rounding in the bound). Each
  // corner is examined once against all of them (a GUI frame brings several).
  // A corner's capsule normal changes only where d_C(p) <= normalReach (SurfaceShading::
  // capsuleNormal's bands): the boxes are padded by the larger of the two.
  constexpr double kMargin = 1e-9;
  core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  double normalReach = 0.0;
  for (const core::Capsule& capsule : capsules) {
    normalReach = std::max(normalReach, shading.normalReach(capsule.radius));
    const double pad = capsule.radius + std::max(maxGuard_, normalReach) + kMargin;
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
        const auto it = rootGrid_.find(rootGridKey(i, j, k));
        if (it == rootGrid_.end()) continue;
        for (const std::uint32_t r : it->second) {
          if (rootStamp_[r] == stamp_) continue;
          rootStamp_[r] = stamp_;
          near.push_back(r);
        }
      }
  std::sort(near.begin(), near.end());
  // Exact faces: the entries are the cut corners (exactCorners), never projected.
  const bool exact = !shading.smoothCacheable();
  // A corner whose normal or shown position changes while its triangles stay: shaded again in
  // place (invalidateSmooth) unless an original-surface triangle uses it (its normal and
  // winding need more than the cache holds) or memos are off (a test's reference shading).
  const bool inPlace = reshadeInPlace_ && cornerMemos_;
  for (const std::uint32_t r : near) {
    SmoothCorners& sc = smooth_[r];
    if (sc.entries.empty()) continue;
    const auto& box = rootBox_[r];
    bool apart = false;
    for (int d = 0; d < 3; ++d) apart = apart || box[1][d] < lo[d] || box[0][d] > hi[d];
    if (apart) continue;
    std::uint64_t mask = 0;
    std::uint64_t again = 0;  // cells of the corners shaded again in place
    std::size_t dropped = 0;
    // The triangles using corner c stay; their normals or positions change.
    auto changed = [&](SmoothCorner& c) {
      if (inPlace && !c.boundary) {
        c.reshade = reshadeStamp_;
        again |= c.cells;
      } else {
        mask |= c.cells;
        ++dropped;
      }
    };
    for (std::size_t i = 0; i < sc.entries.size(); ++i) {
      SmoothCorner& c = sc.entries[i];
      if (c.dead) continue;
      bool inBox = true;  // a fixed corner (guard -infinity) too: its capsule normal may change
      for (int d = 0; d < 3 && inBox; ++d) inBox = !(c.p[d] < lo[d] || c.p[d] > hi[d]);
      double dc = 1e300;  // the least signed distance of the capsules
      for (std::size_t k = 0; inBox && k < capsules.size(); ++k)
        dc = std::min(dc, core::SmoothProjector::capsuleDistance(c.p, capsules[k]));
      // The capsule normal of a corner that stays (the shading's, brought up to date here):
      // where it changed, the triangles using the corner are shaded again.
      // A cut corner whose memo has no normal yet (its triangles were shaded before the first
      // capsule, as a carved CT mesh's bone surface is) gets one here: the first capsule near it
      // changes its normal from the face normal.
      auto normalChanged = [&] {
        return dc <= normalReach + kMargin && shading.refreshMemoNormal(r, c.memo, c.p, c.cut);
      };
      if (!inBox || (exact && dc > 0.0) || (!exact && dc > c.guard + kMargin)) {
        if (inBox && normalChanged()) changed(c);
        continue;
      }
      if (dc > 0.0 && !exact) {
        // Outside the capsules, within its guard: projected again here (the shading has every
        // capsule of this update). Where the shown position stays the same bit for bit, only the
        // guard changes and no cell is shaded again.
        double guard = 0.0;
        const core::Vec3 mv = shading.smoothPoint(r, c.p, c.memo.simplex, guard);
        ++smoothProjections_;
        ++counts_.projectedInPlace;
        c.guard = guard + guardSlack_;
        if (std::isfinite(c.guard)) maxGuard_ = std::max(maxGuard_, c.guard);
        float moved[3];
        for (int d = 0; d < 3; ++d) moved[d] = static_cast<float>(mv[d]);
        if (std::memcmp(moved, c.moved, sizeof moved) == 0) {
          if (normalChanged()) changed(c);
          continue;
        }
        std::memcpy(c.moved, moved, sizeof moved);
        ++counts_.movedInPlace;
        changed(c);
        continue;
      }
      // Inside one: mostly material it removes, so not projected now. Dropped; its cells
      // are shaded again, and it is projected there if it is still on the surface.
      mask |= c.cells;
      ++dropped;
      ++counts_.droppedInside;
      sc.remove(i);
    }
    if (again != 0) reshadeRoots_.emplace_back(r, again);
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

void ChunkedSurface::updateRim(const SurfaceShading& shading,
                               std::vector<std::uint32_t>& dirtyChunks) {
  thread_local std::vector<SurfaceShading::RimPoint> points;
  shading.takeNewRim(points);
  if (points.empty() || smooth_.empty()) return;
  struct Patch {
    std::uint32_t root;
    float from[3], to[3];
    std::uint64_t cells;
  };
  std::vector<Patch> patches;
  std::vector<std::uint32_t> around;
  for (const SurfaceShading::RimPoint& pt : points) {
    around.clear();
    shading.rootsSharing(pt.root, pt.simplex, around);
    const std::uint32_t h = cornerHash(pt.x);
    for (const std::uint32_t r : around) {
      if (r >= smooth_.size()) continue;
      SmoothCorner* c = smooth_[r].find(pt.x, h);
      if (c == nullptr) continue;  // projected as a rim corner when it is first shaded
      double guard = 0.0;
      const core::Vec3 mv = shading.smoothPoint(r, c->p, c->memo.simplex, guard);
      ++smoothProjections_;
      c->guard = guard + guardSlack_;
      if (std::isfinite(c->guard)) maxGuard_ = std::max(maxGuard_, c->guard);
      Patch pa{r, {}, {}, c->cells};
      for (int d = 0; d < 3; ++d) pa.to[d] = static_cast<float>(mv[d]);
      if (std::memcmp(pa.to, c->moved, sizeof pa.to) == 0) continue;
      std::memcpy(pa.from, c->moved, sizeof pa.from);
      std::memcpy(c->moved, pa.to, sizeof pa.to);
      patches.push_back(pa);
    }
  }
  std::sort(patches.begin(), patches.end(),
            [](const Patch& a, const Patch& b) { return a.root < b.root; });
  // Per root, one pass over the triangles of the cells that used the patched corners.
  for (std::size_t i = 0; i < patches.size();) {
    const std::uint32_t r = patches[i].root;
    std::size_t e = i;
    std::uint64_t mask = 0;
    for (; e < patches.size() && patches[e].root == r; ++e) mask |= patches[e].cells;
    RootTris& rt = rootTris_[r];
    for (std::size_t t = 0; t < rt.cell.size(); ++t) {
      if (!((mask >> rt.cell[t]) & 1u)) continue;
      bool patched = false;
      for (int k = 0; k < 3; ++k) {
        float* q = &rt.pos[9 * t + 3 * k];
        for (std::size_t j = i; j < e; ++j) {
          if (std::memcmp(q, patches[j].from, sizeof patches[j].from) == 0) {
            std::memcpy(q, patches[j].to, sizeof patches[j].to);
            patched = true;
            break;
          }
        }
      }
      // As RootTris::add: the winding follows the corner normals (a folded triangle, or one
      // that a moved rim corner unfolds again).
      if (patched) shading.orientShown(&rt.pos[9 * t], &rt.nrm[9 * t]);
    }
    if (r < chunkOfRoot_.size()) dirtyChunks.push_back(chunkOfRoot_[r]);
    i = e;
  }
}

void ChunkedSurface::clearSmoothCache() {
  for (SmoothCorners& sc : smooth_) sc = SmoothCorners(arena_.resource());
  // The cached triangles no longer name entries (never shaded in place until re-extracted).
  for (RootTris& rt : rootTris_) std::fill(rt.ids.begin(), rt.ids.end(), kNoCorners);
  maxGuard_ = 0.0;
}

}  // namespace tetdrill::render
