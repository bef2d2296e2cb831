// SPDX-License-Identifier: AGPL-3.0-or-later
// The mesh checks a 3D-printing slicer makes, as slow brute-force oracles for the smooth cut
// surface (issue 16, core/smooth_surface.h): closed, manifold, consistently oriented (edge uses),
// and no self-intersections: no two triangles crossing, and none touching where they share no
// edge or corner (brute force over all pairs whose boxes overlap; the distances come from the
// erosion oracles' geometry, not from the code under test). Shared by the core and io tests.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "oracle_geometry.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::smooth_checks {

namespace tc = tetdrill::core;

inline tc::Vec3 pt(const tc::SurfaceMesh& s, std::uint32_t i) {
  return {s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
}

// Closed and consistently oriented: every directed edge has as many twins (b, a) as copies.
inline bool closedOriented(const tc::SurfaceMesh& s) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : s.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : directed) {
    const auto it = directed.find({e.second, e.first});
    if (it == directed.end() || it->second != n) return false;
  }
  return true;
}

inline std::map<std::pair<std::uint32_t, std::uint32_t>, int> undirectedUses(
    const tc::SurfaceMesh& s) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> undirected;
  for (const auto& t : s.triangles) {
    for (int k = 0; k < 3; ++k) {
      ++undirected[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    }
  }
  return undirected;
}

// The vertices of edges in more than two triangles (the exact surface has a few: two sub-tets
// of material that touch along an edge only).
inline std::set<std::uint32_t> nonManifoldVertices(const tc::SurfaceMesh& s) {
  std::set<std::uint32_t> v;
  for (const auto& [e, n] : undirectedUses(s)) {
    if (n > 2) v.insert({e.first, e.second});
  }
  return v;
}

inline std::size_t nonManifoldEdges(const tc::SurfaceMesh& s) {
  std::size_t n = 0;
  for (const auto& [e, c] : undirectedUses(s)) n += c > 2;
  return n;
}

// Closed, manifold and oriented: every edge in exactly two triangles, once in each direction.
inline bool closedManifoldOriented(const tc::SurfaceMesh& s) {
  return closedOriented(s) && nonManifoldEdges(s) == 0;
}

inline double enclosedVolume(const tc::SurfaceMesh& s) {
  double v = 0.0;
  for (const auto& t : s.triangles) {
    v += tc::dot(pt(s, t[0]), tc::cross(pt(s, t[1]), pt(s, t[2]))) / 6.0;
  }
  return v;
}

inline double area(const tc::SurfaceMesh& s, std::size_t t) {
  const auto& tr = s.triangles[t];
  return 0.5 * tc::norm(tc::cross(tc::sub(pt(s, tr[1]), pt(s, tr[0])),
                                  tc::sub(pt(s, tr[2]), pt(s, tr[0]))));
}

inline tc::Vec3 centroid(const tc::SurfaceMesh& s, std::size_t t) {
  const auto& tr = s.triangles[t];
  return tc::scale(tc::add(tc::add(pt(s, tr[0]), pt(s, tr[1])), pt(s, tr[2])), 1.0 / 3.0);
}

// Segment [p, q] crosses triangle (a, b, c) at a point at least `eps` from `skip` (if any).
inline bool segmentHitsTriangle(const tc::Vec3& p, const tc::Vec3& q, const tc::Vec3& a,
                                const tc::Vec3& b, const tc::Vec3& c, const tc::Vec3* skip) {
  const tc::Vec3 n = tc::cross(tc::sub(b, a), tc::sub(c, a));
  const double dp = tc::dot(tc::sub(p, a), n);
  const double dq = tc::dot(tc::sub(q, a), n);
  if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0) || dp == dq) return false;
  const double t = dp / (dp - dq);
  const tc::Vec3 x = tc::lerp(p, q, t);
  const double n2 = tc::norm2(n);
  const double u = tc::dot(tc::cross(tc::sub(b, x), tc::sub(c, x)), n) / n2;
  const double v = tc::dot(tc::cross(tc::sub(c, x), tc::sub(a, x)), n) / n2;
  const double w = 1.0 - u - v;
  const double e = 1e-9;
  if (u < e || v < e || w < e) return false;  // touching an edge is not crossing
  if (skip && tc::dist(x, *skip) < 1e-7) return false;
  return true;
}

// Distance from segment [p, q] to triangle t (0 where it passes through).
inline double segmentTriangleDistance(const tc::Vec3& p, const tc::Vec3& q,
                                      const std::array<tc::Vec3, 3>& t) {
  if (segmentHitsTriangle(p, q, t[0], t[1], t[2], nullptr)) return 0.0;
  double d = std::min(tc::dist(p, oracle::closestPointOnTriangle(p, t[0], t[1], t[2])),
                      tc::dist(q, oracle::closestPointOnTriangle(q, t[0], t[1], t[2])));
  for (int k = 0; k < 3; ++k) {
    d = std::min(d, oracle::segmentSegmentDistance(p, q, t[k], t[(k + 1) % 3]));
  }
  return d;
}

// Pairs of triangles (boxes overlapping) that the mesh's topology does not let meet:
// - `crossing`: an edge of one passes through the other's interior, away from a shared corner
//   (skipAt: pairs at these vertices are not counted);
// - `touching`: closer than `delta` without crossing, where they share no corner; sharing one, an
//   opposite edge within delta of the other (two triangles at a common corner meet elsewhere only
//   so); sharing an edge, a far corner within delta of the other or their free edges within delta
//   (folded onto each other).
struct PairCounts {
  std::size_t crossing = 0, touching = 0;
};

inline PairCounts badPairs(const tc::SurfaceMesh& s, double delta = 1e-6,
                           const std::set<std::uint32_t>& skipAt = {}) {
  const std::size_t n = s.triangles.size();
  std::vector<std::array<double, 6>> box(n);
  for (std::size_t t = 0; t < n; ++t) {
    box[t] = {1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
    for (const std::uint32_t v : s.triangles[t]) {
      for (int d = 0; d < 3; ++d) {
        box[t][2 * d] = std::min(box[t][2 * d], s.points[3 * v + d] - delta);
        box[t][2 * d + 1] = std::max(box[t][2 * d + 1], s.points[3 * v + d] + delta);
      }
    }
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return box[a][0] < box[b][0]; });
  PairCounts out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t A = order[i];
    for (std::size_t j = i + 1; j < n && box[order[j]][0] <= box[A][1]; ++j) {
      const std::size_t B = order[j];
      if (box[B][2] > box[A][3] || box[B][3] < box[A][2] || box[B][4] > box[A][5] ||
          box[B][5] < box[A][4]) {
        continue;
      }
      const auto& ta = s.triangles[A];
      const auto& tb = s.triangles[B];
      int shared = 0;
      std::uint32_t sv = 0;
      for (const auto x : ta) {
        for (const auto y : tb) {
          if (x == y) {
            ++shared;
            sv = x;
          }
        }
      }
      bool near = false;
      for (const auto x : ta) near = near || skipAt.count(x);
      for (const auto y : tb) near = near || skipAt.count(y);
      if (near) continue;
      const std::array<tc::Vec3, 3> a{pt(s, ta[0]), pt(s, ta[1]), pt(s, ta[2])};
      const std::array<tc::Vec3, 3> b{pt(s, tb[0]), pt(s, tb[1]), pt(s, tb[2])};
      if (shared <= 1) {
        const tc::Vec3 svp = pt(s, sv);
        const tc::Vec3* skip = shared == 1 ? &svp : nullptr;
        bool hit = false;
        for (int k = 0; k < 3 && !hit; ++k) {
          hit = segmentHitsTriangle(a[k], a[(k + 1) % 3], b[0], b[1], b[2], skip) ||
                segmentHitsTriangle(b[k], b[(k + 1) % 3], a[0], a[1], a[2], skip);
        }
        if (hit) {
          ++out.crossing;
          continue;
        }
      }
      bool touch = false;
      if (shared == 0) {
        for (int k = 0; k < 3 && !touch; ++k) {
          touch = segmentTriangleDistance(a[k], a[(k + 1) % 3], b) <= delta ||
                  segmentTriangleDistance(b[k], b[(k + 1) % 3], a) <= delta;
        }
      } else if (shared == 1) {
        int ia = 0, ib = 0;
        while (ta[ia] != sv) ++ia;
        while (tb[ib] != sv) ++ib;
        touch = segmentTriangleDistance(a[(ia + 1) % 3], a[(ia + 2) % 3], b) <= delta ||
                segmentTriangleDistance(b[(ib + 1) % 3], b[(ib + 2) % 3], a) <= delta;
      } else if (shared == 2) {
        int fa = 0, fb = 0;  // the far corners
        while (ta[fa] == tb[0] || ta[fa] == tb[1] || ta[fa] == tb[2]) ++fa;
        while (tb[fb] == ta[0] || tb[fb] == ta[1] || tb[fb] == ta[2]) ++fb;
        const tc::Vec3 &c = a[fa], &d = b[fb];
        const tc::Vec3 &p = a[(fa + 1) % 3], &q = a[(fa + 2) % 3];  // the shared edge
        touch = tc::dist(c, oracle::closestPointOnTriangle(c, b[0], b[1], b[2])) <= delta ||
                tc::dist(d, oracle::closestPointOnTriangle(d, a[0], a[1], a[2])) <= delta ||
                oracle::segmentSegmentDistance(c, p, d, q) <= delta ||
                oracle::segmentSegmentDistance(c, q, d, p) <= delta;
      } else {
        touch = true;  // the same triangle twice
      }
      out.touching += touch;
    }
  }
  return out;
}

// The crossing pairs alone (what the tests pinned before the separation).
inline std::size_t selfIntersections(const tc::SurfaceMesh& s,
                                     const std::set<std::uint32_t>& skipAt = {}) {
  return badPairs(s, 1e-6, skipAt).crossing;
}

// The mesh as an STL file stores it: coordinates rounded to float.
inline tc::SurfaceMesh roundedToFloat(tc::SurfaceMesh s) {
  for (double& x : s.points) x = static_cast<double>(static_cast<float>(x));
  return s;
}

}  // namespace tetdrill::smooth_checks
