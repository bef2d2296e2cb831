// SPDX-License-Identifier: AGPL-3.0-or-later
// True cut surfaces (smooth_surface.h), part 2: the mesh clean-up around the projection on the
// merged exact surface: hanging vertices resolved (conform), folds untangled by tangential
// smoothing, long cut edges split, pinched edges split per material wedge; what still touches or
// crosses goes back towards the exact faces in smooth_surface_separation.cpp. smoothSurface()
// drives both.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>
#include <utility>

#include "smooth_surface_work.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

using smooth_detail::folded;
using smooth_detail::freeBasis;
using smooth_detail::normalized;
using smooth_detail::separateMidpoints;
using smooth_detail::separateSheets;
using smooth_detail::Separation;
using smooth_detail::splitPinchedEdges;
using smooth_detail::triNormal;
using smooth_detail::Work;

namespace smooth_detail {

Vec3 triNormal(const Work& w, std::size_t t, double* area) {
  const auto& tr = w.tris[t];
  const Vec3 n = cross(sub(w.pos[tr[1]], w.pos[tr[0]]), sub(w.pos[tr[2]], w.pos[tr[0]]));
  if (area) *area = 0.5 * norm(n);
  return n;
}

// A triangle is folded when its normal points against the surface it should follow: the swept
// boundary's outward normal (into the capsule) for a cut triangle on it, else its exact face's.
bool folded(const Work& w, std::size_t t) {
  double area = 0.0;
  const Vec3 n = triNormal(w, t, &area);
  const auto& tr = w.tris[t];
  Vec3 ref = w.exactNormal[t];
  if (w.cut[t] && w.moved[tr[0]] && w.moved[tr[1]] && w.moved[tr[2]]) {
    const Vec3 c = scale(add(add(w.pos[tr[0]], w.pos[tr[1]]), w.pos[tr[2]]), 1.0 / 3.0);
    double sd = 0.0;
    Vec3 g{};
    if (w.proj.swept().signedDistance(c, sd, &g)) ref = scale(g, -1.0);
  }
  const double l2 = std::max({dist2(w.pos[tr[0]], w.pos[tr[1]]), dist2(w.pos[tr[1]], w.pos[tr[2]]),
                              dist2(w.pos[tr[2]], w.pos[tr[0]])});
  if (area <= 1e-6 * l2) return true;  // degenerate
  return dot(n, ref) <= 0.0;
}

}  // namespace smooth_detail

// ---- smoothSurface -----------------------------------------------------------------------

namespace {

// One pass of tangential Laplacian smoothing over `which` (vertex ids): each moves halfway
// towards its neighbours' mean within its constraint and back onto the swept boundary.
void smoothPass(Work& w, const std::vector<std::vector<std::uint32_t>>& ring,
                const std::vector<std::uint32_t>& which) {
  std::vector<Vec3> next(which.size());
  for (std::size_t i = 0; i < which.size(); ++i) {
    const std::uint32_t v = which[i];
    next[i] = w.pos[v];
    if (ring[v].empty()) continue;
    Vec3 avg{0.0, 0.0, 0.0};
    for (const std::uint32_t u : ring[v]) avg = add(avg, w.pos[u]);
    avg = scale(avg, 1.0 / static_cast<double>(ring[v].size()));
    Vec3 d = scale(sub(avg, w.pos[v]), 0.5);
    std::array<Vec3, 3> basis{};
    const int dims = freeBasis(w.con[v], basis);
    Vec3 dt{0.0, 0.0, 0.0};
    for (int k = 0; k < dims; ++k) dt = add(dt, scale(basis[k], dot(d, basis[k])));
    double sd = 0.0;
    Vec3 g{};
    // Free vertices slide in the tangent plane; constrained ones stay in their plane or line
    // (project() below brings either back onto the swept boundary).
    if (dims == 3 && w.proj.swept().signedDistance(w.pos[v], sd, &g)) {
      dt = sub(dt, scale(g, dot(dt, g)));
    }
    Vec3 p = add(w.pos[v], dt);
    if (w.proj.swept().project(p, basis, dims, 2.0 * w.proj.band())) next[i] = p;
  }
  for (std::size_t i = 0; i < which.size(); ++i) w.pos[which[i]] = next[i];
}

std::vector<std::vector<std::uint32_t>> rings(const Work& w) {
  std::vector<std::vector<std::uint32_t>> ring(w.pos.size());
  for (const auto& t : w.tris) {
    for (int k = 0; k < 3; ++k) {
      ring[t[k]].push_back(t[(k + 1) % 3]);
      ring[t[k]].push_back(t[(k + 2) % 3]);
    }
  }
  for (auto& r : ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return ring;
}

std::size_t untangle(Work& w, int iterations) {
  const auto ring = rings(w);
  std::size_t flipped = 0, best = std::numeric_limits<std::size_t>::max();
  int stale = 0;
  for (int it = 0; it <= iterations; ++it) {
    std::vector<std::uint32_t> which;
    flipped = 0;
    for (std::size_t t = 0; t < w.tris.size(); ++t) {
      if (!folded(w, t)) continue;
      ++flipped;
      for (const std::uint32_t v : w.tris[t]) {
        if (w.moved[v]) which.push_back(v);
      }
    }
    if (flipped == 0 || it == iterations || which.empty()) break;
    // Stop when smoothing no longer helps (folds it cannot undo, see the header).
    if (flipped < best) {
      best = flipped;
      stale = 0;
    } else if (++stale >= 5) {
      break;
    }
    // The folded triangles' vertices and their moved neighbours.
    std::vector<std::uint32_t> grown = which;
    for (const std::uint32_t v : which) {
      for (const std::uint32_t u : ring[v]) {
        if (w.moved[u]) grown.push_back(u);
      }
    }
    std::sort(grown.begin(), grown.end());
    grown.erase(std::unique(grown.begin(), grown.end()), grown.end());
    smoothPass(w, ring, grown);
  }
  return flipped;
}

// Red-green split of the edges between two moved vertices longer than `minLen`: new points at the
// exact edge midpoints' constraints, projected onto the swept boundary.
std::size_t subdivide(Work& w, double minLen) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mids;
  const std::uint32_t kNone = 0xFFFFFFFFu;
  for (std::size_t t = 0; t < w.tris.size(); ++t) {
    if (!w.cut[t]) continue;
    const auto& tr = w.tris[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = std::min(tr[k], tr[(k + 1) % 3]);
      const std::uint32_t b = std::max(tr[k], tr[(k + 1) % 3]);
      if (!w.moved[a] || !w.moved[b] || dist(w.pos[a], w.pos[b]) <= minLen) continue;
      if (mids.count({a, b})) continue;
      const Vec3 ex = mid(w.ref[a], w.ref[b]);
      const SurfaceConstraint c =
          w.proj.constraintOf(w.rootId[t], w.proj.snapBary(w.rootId[t], ex));
      std::array<Vec3, 3> basis{};
      const int dims = freeBasis(c, basis);
      Vec3 p = mid(w.pos[a], w.pos[b]);
      if (!w.proj.swept().project(p, basis, dims, 2.0 * w.proj.band())) {
        mids[{a, b}] = kNone;
        continue;
      }
      mids[{a, b}] = static_cast<std::uint32_t>(w.pos.size());
      w.pos.push_back(p);
      w.con.push_back(c);
      w.moved.push_back(1);
      w.ref.push_back(ex);
    }
  }
  auto midOf = [&](std::uint32_t a, std::uint32_t b) {
    const auto it = mids.find({std::min(a, b), std::max(a, b)});
    return it == mids.end() ? kNone : it->second;
  };
  const std::size_t before = w.tris.size();
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint32_t> roots;
  std::vector<Vec3> normals;
  std::vector<std::uint8_t> cut;
  auto emit = [&](std::size_t t, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    tris.push_back({a, b, c});
    roots.push_back(w.rootId[t]);
    normals.push_back(w.exactNormal[t]);
    cut.push_back(w.cut[t]);
  };
  for (std::size_t t = 0; t < before; ++t) {
    const auto tr = w.tris[t];
    std::array<std::uint32_t, 3> m{};
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      m[k] = midOf(tr[k], tr[(k + 1) % 3]);  // on edge k -> k+1
      n += m[k] != kNone;
    }
    if (n == 0) {
      emit(t, tr[0], tr[1], tr[2]);
    } else if (n == 3) {
      emit(t, tr[0], m[0], m[2]);
      emit(t, m[0], tr[1], m[1]);
      emit(t, m[2], m[1], tr[2]);
      emit(t, m[0], m[1], m[2]);
    } else if (n == 1) {
      int k = 0;
      while (m[k] == kNone) ++k;
      const std::uint32_t a = tr[k], b = tr[(k + 1) % 3], c = tr[(k + 2) % 3];
      emit(t, a, m[k], c);
      emit(t, m[k], b, c);
    } else {
      int k = 0;  // the unsplit edge k -> k+1
      while (m[k] != kNone) ++k;
      const std::uint32_t a = tr[k], b = tr[(k + 1) % 3], c = tr[(k + 2) % 3];
      const std::uint32_t mbc = m[(k + 1) % 3], mca = m[(k + 2) % 3];
      emit(t, mca, mbc, c);
      // The quad a, b, mbc, mca: split along its shorter diagonal.
      if (dist2(w.pos[a], w.pos[mbc]) <= dist2(w.pos[b], w.pos[mca])) {
        emit(t, a, b, mbc);
        emit(t, a, mbc, mca);
      } else {
        emit(t, a, b, mca);
        emit(t, b, mbc, mca);
      }
    }
  }
  w.tris = std::move(tris);
  w.rootId = std::move(roots);
  w.exactNormal = std::move(normals);
  w.cut = std::move(cut);
  return w.tris.size() - before;
}

// Where the cut leaves through the original surface, a triangle of it may end with all three
// corners on the rim curve: a sliver, inverted when the curve bends the wrong way. Such a
// sliver goes by collapsing its edge from a corner on the rim curve into a neighbour on it, when
// the two share exactly the two triangles of that edge (link condition: the surface stays manifold)
// and no triangle around the kept corner folds.
std::size_t collapseRimSlivers(Work& w) {
  std::size_t collapsed = 0;
  for (int pass = 0; pass < 4; ++pass) {
    std::vector<std::vector<std::uint32_t>> around(w.pos.size());
    for (std::uint32_t t = 0; t < w.tris.size(); ++t) {
      for (const std::uint32_t v : w.tris[t]) around[v].push_back(t);
    }
    std::vector<std::uint8_t> dead(w.tris.size(), 0), touched(w.pos.size(), 0);
    std::size_t before = collapsed;
    for (std::uint32_t t = 0; t < w.tris.size(); ++t) {
      if (dead[t] || w.cut[t] || !folded(w, t)) continue;
      const auto tr = w.tris[t];
      bool done = false;
      for (int k = 0; k < 3 && !done; ++k) {
        const std::uint32_t u = tr[k];
        // u: a corner that only moved within the original surface (on the rim curve).
        if (!w.moved[u] || w.con[u].planes != 1 || touched[u]) continue;
        for (int j = 1; j < 3 && !done; ++j) {
          const std::uint32_t v = tr[(k + j) % 3];
          if (touched[v] || !w.moved[v] || w.con[v].planes == 0) continue;
          // Neighbours of u and of v (through live triangles).
          std::vector<std::uint32_t> nu, nv, shared;
          std::vector<std::uint32_t> both;  // triangles holding u and v
          for (const std::uint32_t a : around[u]) {
            if (dead[a]) continue;
            bool hasV = false;
            for (const std::uint32_t x : w.tris[a]) {
              if (x != u) nu.push_back(x);
              hasV = hasV || x == v;
            }
            if (hasV) both.push_back(a);
          }
          for (const std::uint32_t a : around[v]) {
            if (dead[a]) continue;
            for (const std::uint32_t x : w.tris[a]) {
              if (x != v) nv.push_back(x);
            }
          }
          if (both.size() != 2) continue;
          std::sort(nu.begin(), nu.end());
          nu.erase(std::unique(nu.begin(), nu.end()), nu.end());
          std::sort(nv.begin(), nv.end());
          nv.erase(std::unique(nv.begin(), nv.end()), nv.end());
          std::set_intersection(nu.begin(), nu.end(), nv.begin(), nv.end(),
                                std::back_inserter(shared));
          if (shared.size() != 2) continue;
          // Try it: u's other triangles take v; none may fold (the sliver itself goes).
          std::vector<std::pair<std::uint32_t, std::array<std::uint32_t, 3>>> undo;
          bool ok = true;
          for (const std::uint32_t a : around[u]) {
            if (dead[a] || a == both[0] || a == both[1]) continue;
            undo.push_back({a, w.tris[a]});
            for (auto& x : w.tris[a]) {
              if (x == u) x = v;
            }
            ok = ok && !folded(w, a);
          }
          if (!ok) {
            for (const auto& [a, old] : undo) w.tris[a] = old;
            continue;
          }
          dead[both[0]] = dead[both[1]] = 1;
          for (const std::uint32_t a : around[u]) {
            if (!dead[a]) around[v].push_back(a);
          }
          touched[u] = touched[v] = 1;
          for (const std::uint32_t x : shared) touched[x] = 1;
          ++collapsed;
          done = true;
        }
      }
    }
    std::size_t keep = 0;
    for (std::size_t t = 0; t < w.tris.size(); ++t) {
      if (dead[t]) continue;
      w.tris[keep] = w.tris[t];
      w.rootId[keep] = w.rootId[t];
      w.exactNormal[keep] = w.exactNormal[t];
      w.cut[keep] = w.cut[t];
      ++keep;
    }
    w.tris.resize(keep);
    w.rootId.resize(keep);
    w.exactNormal.resize(keep);
    w.cut.resize(keep);
    if (collapsed == before) break;
  }
  return collapsed;
}

// The exact surface has hanging vertices where a coarse leaf's exposed face meets finer faces
// (their vertices lie on its edges). Moving vertices would open cracks there, so first split
// every such triangle into a fan at the points on its edge: afterwards every edge has a twin.
void conform(std::vector<Vec3>& pos, std::vector<std::array<std::uint32_t, 3>>& tris,
             std::vector<std::uint32_t>& rootId) {
  using Edge = std::pair<std::uint32_t, std::uint32_t>;
  std::map<Edge, int> directed;
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  std::multimap<std::uint32_t, std::uint32_t> open;  // unmatched edges by start vertex
  for (const auto& [e, n] : directed) {
    if (!directed.count({e.second, e.first})) open.insert({e.first, e.second});
  }
  if (open.empty()) return;
  auto onSegment = [&](std::uint32_t a, std::uint32_t b, std::uint32_t x, double& t) {
    const Vec3 ab = sub(pos[b], pos[a]);
    const Vec3 ax = sub(pos[x], pos[a]);
    const double l2 = norm2(ab);
    t = dot(ax, ab) / l2;
    return t > 1e-9 && t < 1.0 - 1e-9 && norm2(cross(ax, ab)) <= 1e-18 * l2 * l2;
  };
  // The points strictly inside edge a -> b that the other side's open edges pass through.
  auto hanging = [&](std::uint32_t a, std::uint32_t b) {
    std::vector<std::pair<double, std::uint32_t>> pts;
    std::uint32_t at = b;
    for (int guard = 0; guard < 4096; ++guard) {
      bool stepped = false;
      const auto range = open.equal_range(at);
      for (auto it = range.first; it != range.second; ++it) {
        double t = 0.0;
        if (it->second == a) return pts;
        if (onSegment(a, b, it->second, t)) {
          pts.push_back({t, it->second});
          at = it->second;
          stepped = true;
          break;
        }
      }
      if (!stepped) return std::vector<std::pair<double, std::uint32_t>>{};
    }
    return std::vector<std::pair<double, std::uint32_t>>{};
  };
  std::vector<std::size_t> work(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) work[t] = t;
  while (!work.empty()) {
    const std::size_t t = work.back();
    work.pop_back();
    const auto tr = tris[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tr[k], b = tr[(k + 1) % 3], c = tr[(k + 2) % 3];
      if (directed.count({b, a})) continue;
      auto pts = hanging(a, b);
      if (pts.empty()) continue;
      std::sort(pts.begin(), pts.end());
      std::uint32_t prev = a;
      bool first = true;
      for (const auto& [u, m] : pts) {
        if (first) {
          tris[t] = {prev, m, c};
          work.push_back(t);
          first = false;
        } else {
          tris.push_back({prev, m, c});
          rootId.push_back(rootId[t]);
          work.push_back(tris.size() - 1);
        }
        directed[{prev, m}] = 1;
        prev = m;
      }
      tris.push_back({prev, b, c});
      rootId.push_back(rootId[t]);
      work.push_back(tris.size() - 1);
      directed[{prev, b}] = 1;
      directed[{c, a}] = 1;  // unchanged edges keep their entries
      break;
    }
  }
}

}  // namespace

SurfaceMesh smoothSurface(const HierarchicalMesh& mesh, std::span<const Capsule> capsules,
                          const SmoothSurfaceParams& params, SmoothSurfaceStats* stats) {
  return smoothSurface(mesh, mesh.visibleSurface(), capsules, params, stats);
}

SurfaceMesh smoothSurface(const HierarchicalMesh& mesh, const SurfaceMesh& exact,
                          std::span<const Capsule> capsules, const SmoothSurfaceParams& params,
                          SmoothSurfaceStats* stats) {
  SmoothSurfaceStats st;
  const SmoothProjector proj(mesh, capsules, params.band);
  Work w{proj, {}, {}, {}, {}, exact.triangles, exact.rootId, {}, {}};
  const std::size_t nv = exact.points.size() / 3;
  w.pos.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    w.pos[i] = {exact.points[3 * i], exact.points[3 * i + 1], exact.points[3 * i + 2]};
  }
  conform(w.pos, w.tris, w.rootId);
  w.ref = w.pos;
  // Per vertex: a root holding it (its constraint does not depend on which), on a cut face.
  std::vector<std::uint32_t> rootOf(nv, kNoTet);
  std::vector<std::uint8_t> onCut(nv, 0);
  w.cut.resize(w.tris.size());
  w.exactNormal.resize(w.tris.size());
  for (std::size_t t = 0; t < w.tris.size(); ++t) {
    const auto& tr = w.tris[t];
    const std::uint32_t r = w.rootId[t];
    std::array<bool, 4> allZero{true, true, true, true};
    for (const std::uint32_t v : tr) {
      if (rootOf[v] == kNoTet) rootOf[v] = r;
      const auto b = proj.snapBary(r, w.pos[v]);
      for (int j = 0; j < 4; ++j) allZero[j] = allZero[j] && b[j] == 0.0;
    }
    bool boundary = false;
    for (int j = 0; j < 4; ++j) {
      if (allZero[j] && proj.constraintOf(r, {j == 0 ? 0.0 : 1.0, j == 1 ? 0.0 : 1.0,
                                              j == 2 ? 0.0 : 1.0, j == 3 ? 0.0 : 1.0})
                                .planes == 1) {
        boundary = true;
      }
    }
    w.cut[t] = boundary ? 0 : 1;
    if (!boundary) {
      for (const std::uint32_t v : tr) onCut[v] = 1;
    }
    w.exactNormal[t] = normalized(triNormal(w, t));
  }
  w.con.resize(nv);
  w.moved.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (rootOf[v] == kNoTet) continue;
    w.con[v] = proj.constraintOf(rootOf[v], proj.snapBary(rootOf[v], w.pos[v]));
    if (proj.move(w.pos[v], w.con[v], onCut[v] != 0)) {
      w.moved[v] = 1;
      ++st.movedVertices;
      if (w.con[v].planes > 0) ++st.rimVertices;
    }
  }
  for (std::size_t t = 0; t < w.tris.size(); ++t) st.flippedAfterMove += folded(w, t);

  if (params.smoothingPasses > 0 && st.movedVertices > 0) {
    std::vector<std::uint32_t> all;
    for (std::uint32_t v = 0; v < nv; ++v) {
      if (w.moved[v]) all.push_back(v);
    }
    const auto ring = rings(w);
    for (int k = 0; k < params.smoothingPasses; ++k) smoothPass(w, ring, all);
  }
  untangle(w, params.untangleIterations);
  for (int s = 0; s < std::clamp(params.subdivisions, 0, 3); ++s) {
    st.addedTriangles += subdivide(w, proj.band() / 3.0 / static_cast<double>(1 << s));
  }
  st.flippedAtEnd = untangle(w, params.untangleIterations);
  // Inverted rim slivers: collapsed without the separation; with it they go back towards their
  // exact faces instead (a collapse would change the exact surface the separation relies on).
  if (params.separationRounds <= 0 && st.flippedAtEnd > 0 && collapseRimSlivers(w) > 0) {
    st.flippedAtEnd = untangle(w, params.untangleIterations);
  }
  std::vector<std::uint32_t> parent;
  const std::size_t trisBefore = w.tris.size();
  const auto pinched = splitPinchedEdges(w.ref, w.pos, w.tris, w.rootId, parent);
  for (std::size_t t = trisBefore; t < w.tris.size(); ++t) {
    w.cut.push_back(w.cut[parent[t - trisBefore]]);
    w.exactNormal.push_back(w.exactNormal[parent[t - trisBefore]]);
  }
  w.moved.resize(w.pos.size(), 0);
  w.con.resize(w.pos.size());
  separateMidpoints(w, pinched, 1e-3 * proj.band());
  if (params.separationRounds > 0) {
    const Separation sep = separateSheets(w, 1e-4 * proj.band(), params.separationRounds);
    st.offendingBefore = sep.offendingBefore;
    st.offendingAtEnd = sep.offendingAfter;
    st.relaxedVertices = sep.relaxed;
  }
  SurfaceMesh out;
  out.points.reserve(3 * w.pos.size());
  for (const Vec3& p : w.pos) out.points.insert(out.points.end(), {p[0], p[1], p[2]});
  out.triangles = std::move(w.tris);
  out.rootId = std::move(w.rootId);
  if (stats) *stats = st;
  return out;
}

}  // namespace tetdrill::core
