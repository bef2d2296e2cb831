// SPDX-License-Identifier: AGPL-3.0-or-later
// True cut surfaces (smooth_surface.h), part 2: the mesh clean-up around the projection on the
// merged exact surface: hanging vertices resolved (conform), folds untangled by tangential
// smoothing, long cut edges split, pinched edges split per material wedge, and what still touches
// or crosses moved back towards the exact faces (separateSheets); smoothSurface() drives it.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>
#include <utility>

#include "smooth_surface_internal.h"
#include "tetdrill/core/contact.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

using smooth_detail::freeBasis;
using smooth_detail::normalized;

// ---- smoothSurface -----------------------------------------------------------------------

namespace {

struct Work {
  const SmoothProjector& proj;
  std::vector<Vec3> pos;
  std::vector<Vec3> ref;  // exact positions (new points: the exact midpoint they split)
  std::vector<SurfaceConstraint> con;
  std::vector<std::uint8_t> moved;  // on the swept boundary, free to slide on it
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint32_t> rootId;
  std::vector<Vec3> exactNormal;  // per triangle: the exact (parent) face's unit normal
  std::vector<std::uint8_t> cut;  // per triangle: not on the original surface
};

Vec3 triNormal(const Work& w, std::size_t t, double* area = nullptr) {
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

// The exact surface is not manifold where two sub-tets of material touch along an edge only
// (material, void, material, void around it): the edge is in four triangles. Each material wedge
// there gets its own midpoint on that edge (its two triangles found by the angular order around
// the edge), so afterwards every edge is in exactly two triangles. The midpoints of one edge
// start at the same place; the groups are returned (separateMidpoints).
std::vector<std::vector<std::uint32_t>> splitPinchedEdges(
    std::vector<Vec3>& ref, std::vector<Vec3>& pos, std::vector<std::array<std::uint32_t, 3>>& tris,
    std::vector<std::uint32_t>& rootId, std::vector<std::uint32_t>& parent) {
  std::vector<std::vector<std::uint32_t>> groups;
  // A triangle at two pinched edges is split at the first: the second waits for the next pass.
  bool again = true;
  for (int pass = 0; pass < 8 && again; ++pass) {
    again = false;
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> uses;
    for (std::uint32_t t = 0; t < tris.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = tris[t][k], b = tris[t][(k + 1) % 3];
        uses[{std::min(a, b), std::max(a, b)}].push_back(t);
      }
    }
    std::vector<std::uint8_t> split(tris.size(), 0);
    for (const auto& [e, ts] : uses) {
      if (ts.size() <= 2 || ts.size() % 2 != 0) continue;
      const auto [a, b] = e;
      bool fresh = true;
      for (const std::uint32_t t : ts) fresh = fresh && !split[t];
      if (!fresh) {
        again = true;
        continue;
      }
      const Vec3 u = normalized(sub(ref[b], ref[a]));
      const Vec3 e1 = smooth_detail::perpendicular(u);
      const Vec3 e2 = cross(u, e1);
      struct Use {
        double angle;
        std::uint32_t tri;
        bool towardsPlus;  // the outward normal points to increasing angle
      };
      std::vector<Use> around;
      for (const std::uint32_t t : ts) {
        std::uint32_t c = 0;
        for (const std::uint32_t x : tris[t]) {
          if (x != a && x != b) c = x;
        }
        const Vec3 r = sub(ref[c], ref[a]);
        const double angle = std::atan2(dot(r, e2), dot(r, e1));
        const auto& tr = tris[t];
        const Vec3 n = cross(sub(ref[tr[1]], ref[tr[0]]), sub(ref[tr[2]], ref[tr[0]]));
        const Vec3 radial = sub(r, scale(u, dot(r, u)));
        around.push_back({angle, t, dot(n, cross(u, radial)) > 0.0});
      }
      std::sort(around.begin(), around.end(),
                [](const Use& x, const Use& y) { return x.angle < y.angle; });
      // The material is behind each triangle: the partner is the neighbour on that side.
      const std::size_t m = around.size();
      std::vector<std::size_t> partner(m);
      for (std::size_t i = 0; i < m; ++i) {
        partner[i] = around[i].towardsPlus ? (i + m - 1) % m : (i + 1) % m;
      }
      bool consistent = true;
      for (std::size_t i = 0; i < m; ++i) consistent = consistent && partner[partner[i]] == i;
      if (!consistent) continue;
      std::vector<std::uint32_t> group;
      const double nudge = 0.02 * dist(ref[a], ref[b]);
      for (std::size_t i = 0; i < m; ++i) {
        if (partner[i] < i) continue;
        // The exact midpoint moves a little into its wedge, along the bisector of the wedge's
        // angle (from `lo`, whose material lies at increasing angles, to the other face), so the
        // exact surface itself keeps the wedges apart but at a and b.
        const std::size_t lo = around[i].towardsPlus ? partner[i] : i;
        const std::size_t hi = lo == i ? partner[i] : i;
        double span = around[hi].angle - around[lo].angle;
        if (span <= 0.0) span += 2.0 * std::numbers::pi;
        const double bis = around[lo].angle + 0.5 * span;
        const Vec3 into = add(scale(e1, std::cos(bis)), scale(e2, std::sin(bis)));
        const auto mid = static_cast<std::uint32_t>(pos.size());
        pos.push_back(tetdrill::core::mid(pos[a], pos[b]));
        if (&ref != &pos)
          ref.push_back(add(tetdrill::core::mid(ref[a], ref[b]), scale(into, nudge)));
        group.push_back(mid);
        for (const std::uint32_t t : {around[i].tri, around[partner[i]].tri}) {
          const auto tr = tris[t];
          int k = 0;
          while (!((tr[k] == a || tr[k] == b) && (tr[(k + 1) % 3] == a || tr[(k + 1) % 3] == b)))
            ++k;
          tris[t] = {tr[k], mid, tr[(k + 2) % 3]};
          tris.push_back({mid, tr[(k + 1) % 3], tr[(k + 2) % 3]});
          rootId.push_back(rootId[t]);
          parent.push_back(t);
          split[t] = 1;
        }
      }
      groups.push_back(std::move(group));
    }
  }
  return groups;
}

// The midpoints of one pinched edge lie on the same point of the swept boundary after the
// projection: each moves a little into its own wedge (against the mean normal of its triangles),
// so the two sheets meet at no point but a and b.
void separateMidpoints(Work& w, const std::vector<std::vector<std::uint32_t>>& groups, double eps) {
  if (groups.empty()) return;
  std::vector<Vec3> normalSum(w.pos.size(), Vec3{0.0, 0.0, 0.0});
  for (std::size_t t = 0; t < w.tris.size(); ++t) {
    const Vec3 n = normalized(triNormal(w, t));
    for (const std::uint32_t v : w.tris[t]) normalSum[v] = add(normalSum[v], n);
  }
  for (const auto& g : groups) {
    for (const std::uint32_t v : g) {
      w.pos[v] = sub(w.pos[v], scale(normalized(normalSum[v]), eps));
    }
  }
}

// ---- Self-intersections -------------------------------------------------------------------
// The exact surface (w.ref) is free of them: the boundary of a union of sub-tets, whose pinched
// edges splitPinchedEdges opened. The smooth one may not be: where two sheets of material are
// pressed onto the same piece of the swept boundary (the wedges at a pinched edge, the walls of a
// void pocket the erosion left outside the capsules, a rim sliver) they touch or cross. Every
// vertex of an offending pair then goes back towards its exact position by 1/16 each round,
// until no pair offends: each vertex p = ref + s (smooth - ref), s in {1, 15/16, ..., 0} (at 0
// everywhere the pair is exact, so this ends). Every point stays between its smooth and exact
// position, so a grid built once over those boxes finds every pair that can ever meet; a round
// re-tests only the pairs at the vertices it moved. Local: only triangles with a moved vertex
// and the triangles whose boxes meet theirs are looked at.

// Squared distance between segments [p1, q1] and [p2, q2] (Ericson 5.1.9).
double segmentDistance2(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = sub(q1, p1), d2 = sub(q2, p2), r = sub(p1, p2);
  const double a = norm2(d1), e = norm2(d2), f = dot(d2, r);
  double s = 0.0, t = 0.0;
  if (a <= 1e-300 && e <= 1e-300) return norm2(r);
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = dot(d1, r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = dot(d1, d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return dist2(add(p1, scale(d1, s)), add(p2, scale(d2, t)));
}

double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return dot(sub(b, a), cross(sub(c, a), sub(d, a)));
}

// The segment passes through the triangle's interior (strictly; touching is found by distance).
bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                            const Vec3& c) {
  const double sp = orient(a, b, c, p), sq = orient(a, b, c, q);
  if (!((sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0))) return false;
  const double u = orient(p, q, a, b), v = orient(p, q, b, c), x = orient(p, q, c, a);
  return (u > 0.0 && v > 0.0 && x > 0.0) || (u < 0.0 && v < 0.0 && x < 0.0);
}

// Segment [p, q] comes within sqrt(d2max) of triangle t.
bool segmentNearTriangle(const Vec3& p, const Vec3& q, const std::array<Vec3, 3>& t, double d2max) {
  const double pad = std::sqrt(d2max);
  for (int d = 0; d < 3; ++d) {  // boxes apart: far apart
    if (std::min(p[d], q[d]) > std::max({t[0][d], t[1][d], t[2][d]}) + pad ||
        std::max(p[d], q[d]) < std::min({t[0][d], t[1][d], t[2][d]}) - pad) {
      return false;
    }
  }
  if (segmentCrossesTriangle(p, q, t[0], t[1], t[2])) return true;
  if (dist2(p, closestPointOnTriangle(p, t[0], t[1], t[2])) <= d2max) return true;
  if (dist2(q, closestPointOnTriangle(q, t[0], t[1], t[2])) <= d2max) return true;
  for (int k = 0; k < 3; ++k) {
    if (segmentDistance2(p, q, t[k], t[(k + 1) % 3]) <= d2max) return true;
  }
  return false;
}

// Triangles A and B of the surface meet where they should not, or come within `delta`: apart
// (no shared vertex) closer than delta; sharing one vertex, an opposite edge within delta of the
// other triangle (two triangles at a common corner meet elsewhere exactly then: their
// intersection is convex, so it holds a segment from the corner, which leaves one of them through
// its opposite edge inside the other); sharing an edge, folded onto each other (the far corner
// within delta of the other's half-plane); sharing all three: always.
bool offending(const Work& w, const std::array<std::uint32_t, 3>& A,
               const std::array<std::uint32_t, 3>& B, double delta) {
  int shared = 0;
  std::array<int, 3> inB{-1, -1, -1};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (A[i] == B[j]) {
        inB[i] = j;
        ++shared;
      }
    }
  }
  const std::array<Vec3, 3> a{w.pos[A[0]], w.pos[A[1]], w.pos[A[2]]};
  const std::array<Vec3, 3> b{w.pos[B[0]], w.pos[B[1]], w.pos[B[2]]};
  const double d2 = delta * delta;
  if (shared == 0) {
    for (int d = 0; d < 3; ++d) {  // boxes apart by more than delta: far apart
      if (std::min({a[0][d], a[1][d], a[2][d]}) > std::max({b[0][d], b[1][d], b[2][d]}) + delta ||
          std::min({b[0][d], b[1][d], b[2][d]}) > std::max({a[0][d], a[1][d], a[2][d]}) + delta) {
        return false;
      }
    }
    for (int k = 0; k < 3; ++k) {
      if (segmentNearTriangle(a[k], a[(k + 1) % 3], b, d2)) return true;
      if (segmentNearTriangle(b[k], b[(k + 1) % 3], a, d2)) return true;
    }
    return false;
  }
  if (shared == 1) {
    int i = 0;
    while (inB[i] < 0) ++i;
    const int j = inB[i];
    return segmentNearTriangle(a[(i + 1) % 3], a[(i + 2) % 3], b, d2) ||
           segmentNearTriangle(b[(j + 1) % 3], b[(j + 2) % 3], a, d2);
  }
  if (shared == 2) {
    int i = 0;
    while (inB[i] >= 0) ++i;  // A's far corner
    int j = 0;
    while (j == inB[0] || j == inB[1] || j == inB[2]) ++j;  // B's far corner
    const Vec3& e0 = a[(i + 1) % 3];
    const Vec3 u = normalized(sub(a[(i + 2) % 3], e0));
    auto radial = [&](const Vec3& x) {
      const Vec3 r = sub(x, e0);
      return sub(r, scale(u, dot(r, u)));
    };
    const Vec3 ra = radial(a[i]), rb = radial(b[j]);
    const double la = norm(ra), lb = norm(rb);
    if (la <= delta || lb <= delta) return true;  // a needle: degenerate
    if (dot(ra, rb) <= 0.0) return false;
    return norm(cross(ra, rb)) / (la * lb) * std::min(la, lb) <= delta;
  }
  return true;
}

struct Separation {
  std::size_t offendingBefore = 0;  // pairs and folded triangles
  std::size_t offendingAfter = 0;
  std::size_t relaxed = 0;  // vertices moved back towards their exact position
};

Separation separateSheets(Work& w, double delta, int rounds) {
  constexpr double kStep = 1.0 / 16.0;
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  Separation out;
  const std::size_t nv = w.pos.size(), nt = w.tris.size();
  std::vector<std::uint8_t> differs(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) differs[v] = w.pos[v] != w.ref[v];
  using Box = std::array<double, 6>;
  auto boxOf = [&](std::uint32_t t) {
    Box bx{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
    for (const std::uint32_t v : w.tris[t]) {
      for (const Vec3* p : std::array<const Vec3*, 2>{&w.pos[v], &w.ref[v]}) {
        for (int d = 0; d < 3; ++d) {
          bx[2 * d] = std::min(bx[2 * d], (*p)[d] - delta);
          bx[2 * d + 1] = std::max(bx[2 * d + 1], (*p)[d] + delta);
        }
      }
    }
    return bx;
  };
  auto overlap = [](const Box& a, const Box& b) {
    return !(b[0] > a[1] || b[1] < a[0] || b[2] > a[3] || b[3] < a[2] || b[4] > a[5] ||
             b[5] < a[4]);
  };
  // Active triangles: with a vertex off its exact position (only they can offend); their boxes
  // (smooth and exact corners) hold every position the separation gives them.
  std::vector<std::uint32_t> active;
  std::vector<std::uint32_t> slot(nt, kNone);  // triangle -> index in `active`
  for (std::uint32_t t = 0; t < nt; ++t) {
    const auto& tr = w.tris[t];
    if (differs[tr[0]] || differs[tr[1]] || differs[tr[2]]) {
      slot[t] = static_cast<std::uint32_t>(active.size());
      active.push_back(t);
    }
  }
  if (active.empty()) return out;
  const std::size_t na = active.size();
  std::vector<Box> box(na);
  Box all{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  double cell = 0.0;  // twice the mean extent: a few large triangles span several cells
  for (std::size_t a = 0; a < na; ++a) {
    box[a] = boxOf(active[a]);
    double extent = 0.0;
    for (int d = 0; d < 3; ++d) {
      all[2 * d] = std::min(all[2 * d], box[a][2 * d]);
      all[2 * d + 1] = std::max(all[2 * d + 1], box[a][2 * d + 1]);
      extent = std::max(extent, box[a][2 * d + 1] - box[a][2 * d]);
    }
    cell += extent;
  }
  cell = std::max(2.0 * cell / static_cast<double>(na), 4.0 * delta);
  auto cellOf = [&](double x, int d) {
    // Clipped to the active triangles' cells: a large exact triangle looks at those only.
    const double c = std::clamp(x, all[2 * d], all[2 * d + 1]);
    return static_cast<long long>(std::floor(c / cell));
  };
  auto key = [](long long i, long long j, long long k) {
    constexpr long long kOff = 1LL << 20;
    return ((i + kOff) << 42) ^ ((j + kOff) << 21) ^ (k + kOff);
  };
  std::unordered_map<long long, std::vector<std::uint32_t>> grid;  // cell -> active indices
  for (std::uint32_t a = 0; a < na; ++a) {
    const Box& bx = box[a];
    for (long long i = cellOf(bx[0], 0); i <= cellOf(bx[1], 0); ++i) {
      for (long long j = cellOf(bx[2], 1); j <= cellOf(bx[3], 1); ++j) {
        for (long long k = cellOf(bx[4], 2); k <= cellOf(bx[5], 2); ++k) {
          grid[key(i, j, k)].push_back(a);
        }
      }
    }
  }
  // Candidates of each active triangle: the triangles whose boxes overlap its box (an active
  // pair is listed on both sides, an inactive partner on the active side only).
  std::vector<std::vector<std::uint32_t>> cand(na);
  std::vector<std::uint32_t> found;
  for (std::uint32_t t = 0; t < nt; ++t) {
    const std::uint32_t at = slot[t];
    const Box bx = at != kNone ? box[at] : boxOf(t);
    if (at == kNone && !overlap(bx, all)) continue;
    found.clear();
    for (long long i = cellOf(bx[0], 0); i <= cellOf(bx[1], 0); ++i) {
      for (long long j = cellOf(bx[2], 1); j <= cellOf(bx[3], 1); ++j) {
        for (long long k = cellOf(bx[4], 2); k <= cellOf(bx[5], 2); ++k) {
          const auto it = grid.find(key(i, j, k));
          if (it == grid.end()) continue;
          for (const std::uint32_t b : it->second) {
            if (b == at || (at != kNone && b < at) || !overlap(bx, box[b])) continue;
            found.push_back(b);
          }
        }
      }
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (const std::uint32_t b : found) {
      cand[b].push_back(t);
      if (at != kNone) cand[at].push_back(active[b]);
    }
  }
  // The active triangles at each vertex (CSR).
  std::vector<std::uint32_t> first(nv + 1, 0), at;
  for (const std::uint32_t t : active) {
    for (const std::uint32_t v : w.tris[t]) ++first[v + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  at.resize(first[nv]);
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::uint32_t a = 0; a < na; ++a) {
      for (const std::uint32_t v : w.tris[active[a]]) at[fill[v]++] = a;
    }
  }
  std::vector<Vec3> smooth;  // per differing vertex (slot in `sv`)
  std::vector<double> s;
  std::vector<std::uint32_t> sv(nv, kNone);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (!differs[v]) continue;
    sv[v] = static_cast<std::uint32_t>(smooth.size());
    smooth.push_back(w.pos[v]);
    s.push_back(1.0);
  }
  auto offends = [&](std::uint32_t a, std::uint32_t u) {
    return offending(w, w.tris[active[a]], w.tris[u], delta);
  };
  // A triangle of the original surface must keep its face's orientation (a rim sliver inverted
  // within its wall overlaps its neighbours there). Cut triangles are judged by the pairs alone:
  // a closed, consistently oriented surface whose triangles meet only along shared edges and
  // corners is the boundary of a solid, so none of them can be inverted.
  auto inverted = [&](std::uint32_t a) { return !w.cut[active[a]] && folded(w, active[a]); };
  std::vector<std::uint8_t> dirty(na, 1), relaxedOnce(smooth.size(), 0);
  std::vector<std::uint32_t> bad;  // vertices to relax
  for (int round = 0; round <= rounds; ++round) {
    bad.clear();
    std::size_t count = 0;
    for (std::uint32_t a = 0; a < na; ++a) {
      if (!dirty[a]) continue;
      const auto& ta = w.tris[active[a]];
      bool hit = inverted(a);
      count += hit;
      for (const std::uint32_t u : cand[a]) {
        const std::uint32_t b = slot[u];
        if (b != kNone && dirty[b] && b < a) continue;  // tested from b
        if (!offends(a, u)) continue;
        ++count;
        hit = true;
        bad.insert(bad.end(), w.tris[u].begin(), w.tris[u].end());
      }
      if (hit) bad.insert(bad.end(), ta.begin(), ta.end());
    }
    if (round == 0) out.offendingBefore = count;
    std::fill(dirty.begin(), dirty.end(), 0);
    std::sort(bad.begin(), bad.end());
    bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
    bool changed = false;
    for (const std::uint32_t v : bad) {
      const std::uint32_t k = sv[v];
      if (k == kNone || s[k] == 0.0) continue;
      s[k] = std::max(0.0, s[k] - kStep);
      w.pos[v] = s[k] > 0.0 ? lerp(w.ref[v], smooth[k], s[k]) : w.ref[v];
      if (!relaxedOnce[k]) {
        relaxedOnce[k] = 1;
        ++out.relaxed;
      }
      changed = true;
      for (std::uint32_t i = first[v]; i < first[v + 1]; ++i) dirty[at[i]] = 1;
    }
    if (count == 0 || !changed || round == rounds) break;
  }
  // The final count, over every candidate pair.
  for (std::uint32_t a = 0; a < na; ++a) {
    out.offendingAfter += inverted(a);
    for (const std::uint32_t u : cand[a]) {
      const std::uint32_t b = slot[u];
      if (b != kNone && b < a) continue;
      out.offendingAfter += offends(a, u);
    }
  }
  return out;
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
