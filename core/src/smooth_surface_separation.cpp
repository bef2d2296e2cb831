// SPDX-License-Identifier: AGPL-3.0-or-later
// True cut surfaces (smooth_surface.h), part 3: the two clean-up steps that make the smooth
// surface one a 3D-printing slicer accepts: pinched edges split per material wedge (manifold),
// then no two triangles touching or crossing. smoothSurface() (smooth_surface_cleanup.cpp)
// calls them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>
#include <utility>

#include "smooth_surface_work.h"
#include "tetdrill/core/contact.h"

namespace tetdrill::core::smooth_detail {

namespace {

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

}  // namespace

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

}  // namespace tetdrill::core::smooth_detail
