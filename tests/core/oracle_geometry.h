// SPDX-License-Identifier: AGPL-3.0-or-later
// Slow, obviously-correct geometry for the erosion oracles (issue 3, Correctness (a)-(e)) and the
// erosion benchmark. Everything here uses only the public core API types: no engine internals.
// Header-only so that bench/ can share the mesh generator and the distance functions.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::oracle {

using core::Vec3;

// ---- small vector algebra ----------------------------------------------------------------------
inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 lerp(const Vec3& a, const Vec3& b, double t) { return add(a, scale(sub(b, a), t)); }
inline double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return dot(a, cross(b, c)); }

// ---- meshes -------------------------------------------------------------------------------------

/// A "random Delaunay-like" mesh without TetGen: an nx*ny*nz grid of cubes of side h starting at
/// `origin`, interior grid points jittered by up to jitter*h per axis (boundary points stay on the
/// box, so the material is exactly the box), each cube split into the 6 Kuhn/Freudenthal tets
/// around its main diagonal (the same split in every cube, hence conforming). Random density in
/// [400, 1600] HU. validateAndOrient() is applied.
inline core::TetMesh makeJitteredKuhnMesh(int nx, int ny, int nz, double h, const Vec3& origin,
                                          double jitter, std::uint32_t seed) {
  core::TetMesh mesh;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uj(-jitter * h, jitter * h);
  auto id = [&](int i, int j, int k) {
    return static_cast<std::uint32_t>((k * (ny + 1) + j) * (nx + 1) + i);
  };
  for (int k = 0; k <= nz; ++k) {
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        Vec3 p{origin[0] + i * h, origin[1] + j * h, origin[2] + k * h};
        const bool interior = i > 0 && i < nx && j > 0 && j < ny && k > 0 && k < nz;
        if (interior) {
          for (double& c : p) c += uj(rng);
        }
        mesh.points.insert(mesh.points.end(), p.begin(), p.end());
      }
    }
  }
  static constexpr int kPerms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                       {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::uniform_real_distribution<float> ud(400.0F, 1600.0F);
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        for (const auto& perm : kPerms) {
          std::array<int, 3> c{i, j, k};
          std::array<std::uint32_t, 4> tet{};
          tet[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[perm[s]];
            tet[s + 1] = id(c[0], c[1], c[2]);
          }
          mesh.tets.push_back(tet);
          mesh.density.push_back(ud(rng));
        }
      }
    }
  }
  core::validateAndOrient(mesh, "jittered Kuhn mesh");
  return mesh;
}

/// Random capsules (fixed seed): short strokes whose ends lie in the box [lo, hi] enlarged by
/// `margin`, radii in [rMin, rMax]; some are spheres (a == b).
inline std::vector<core::Capsule> randomCapsules(int count, const Vec3& lo, const Vec3& hi,
                                                 double margin, double rMin, double rMax,
                                                 double maxLength, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<core::Capsule> out;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int n = 0; n < count; ++n) {
    core::Capsule c;
    for (int d = 0; d < 3; ++d) {
      c.a[d] = lo[d] - margin + u01(rng) * (hi[d] - lo[d] + 2 * margin);
    }
    c.radius = rMin + u01(rng) * (rMax - rMin);
    if (n % 3 == 0) {
      c.b = c.a;
    } else {
      Vec3 dir{u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5};
      const double len = u01(rng) * maxLength;
      c.b = add(c.a, scale(dir, len / std::max(norm(dir), 1e-12)));
    }
    out.push_back(c);
  }
  return out;
}

// ---- distances ----------------------------------------------------------------------------------

/// Distance from p to the segment [a, b].
inline double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub(b, a);
  const double len2 = dot(ab, ab);
  double t = len2 > 0 ? dot(sub(p, a), ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return norm(sub(p, add(a, scale(ab, t))));
}

/// Closest point to p on triangle (a, b, c), by the Voronoi regions of its vertices and edges.
inline Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return add(a, scale(ab, d1 / (d1 - d3)));
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return add(a, scale(ac, d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return add(b, scale(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
  }
  const double denom = 1.0 / (va + vb + vc);
  return add(a, add(scale(ab, vb * denom), scale(ac, vc * denom)));
}

/// Distance between segments [p0, p1] and [q0, q1] (minimises over the clamped parameters; the
/// parallel case falls back to the four endpoint distances, which is exact for it).
inline double segmentSegmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0,
                                     const Vec3& q1) {
  const Vec3 d1 = sub(p1, p0), d2 = sub(q1, q0), r = sub(p0, q0);
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  double best = std::min({pointSegmentDistance(p0, q0, q1), pointSegmentDistance(p1, q0, q1),
                          pointSegmentDistance(q0, p0, p1), pointSegmentDistance(q1, p0, p1)});
  if (a <= 0 || e <= 0) return best;
  const double b = dot(d1, d2), c = dot(d1, r);
  const double denom = a * e - b * b;
  if (denom > 1e-14 * a * e) {
    const double s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
    const double t = std::clamp((b * s + f) / e, 0.0, 1.0);
    const double s2 = std::clamp((b * t - c) / a, 0.0, 1.0);
    best = std::min(best, norm(sub(add(p0, scale(d1, s2)), add(q0, scale(d2, t)))));
  }
  return best;
}

/// True when the segment [a, b] meets the closed tet (clipped against its 4 half-spaces).
inline bool segmentMeetsTet(const Vec3& a, const Vec3& b, const std::array<Vec3, 4>& v) {
  double t0 = 0.0, t1 = 1.0;
  for (int f = 0; f < 4; ++f) {
    const Vec3& q0 = v[(f + 1) % 4];
    const Vec3& q1 = v[(f + 2) % 4];
    const Vec3& q2 = v[(f + 3) % 4];
    Vec3 n = cross(sub(q1, q0), sub(q2, q0));
    if (dot(n, sub(v[f], q0)) < 0) n = scale(n, -1.0);  // inward normal
    const double fa = dot(n, sub(a, q0));
    const double fb = dot(n, sub(b, q0));
    if (fa < 0 && fb < 0) return false;
    if (fa < 0) t0 = std::max(t0, fa / (fa - fb));
    if (fb < 0) t1 = std::min(t1, fa / (fa - fb));
    if (t0 > t1) return false;
  }
  return true;
}

/// Distance between the segment [a, b] and the solid tet v (0 when they meet).
inline double segmentTetDistance(const Vec3& a, const Vec3& b, const std::array<Vec3, 4>& v) {
  if (segmentMeetsTet(a, b, v)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (int f = 0; f < 4; ++f) {
    const Vec3& q0 = v[(f + 1) % 4];
    const Vec3& q1 = v[(f + 2) % 4];
    const Vec3& q2 = v[(f + 3) % 4];
    best = std::min(best, norm(sub(a, closestPointOnTriangle(a, q0, q1, q2))));
    best = std::min(best, norm(sub(b, closestPointOnTriangle(b, q0, q1, q2))));
  }
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) best = std::min(best, segmentSegmentDistance(a, b, v[i], v[j]));
  }
  return best;
}

/// Distance from p to the capsule's surface, negative inside.
inline double capsuleSignedDistance(const core::Capsule& c, const Vec3& p) {
  return pointSegmentDistance(p, c.a, c.b) - c.radius;
}

// ---- sub-tet set with point location -----------------------------------------------------------

/// The remaining sub-tets, copied out of SubTetMesh, with a uniform grid of their bounding boxes so
/// that "which sub-tets contain p" is a brute-force test over a handful of candidates.
class SubTetIndex {
 public:
  explicit SubTetIndex(const core::SubTetMesh& m) : depth_(m.depth) {
    const std::size_t n = m.tets.size();
    verts_.resize(n);
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::size_t t = 0; t < n; ++t) {
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t v = m.tets[t][k];
        verts_[t][k] = {m.points[3 * v], m.points[3 * v + 1], m.points[3 * v + 2]};
        for (int d = 0; d < 3; ++d) {
          lo[d] = std::min(lo[d], verts_[t][k][d]);
          hi[d] = std::max(hi[d], verts_[t][k][d]);
        }
      }
    }
    if (n == 0) return;
    lo_ = lo;
    const double cells = std::max(1.0, std::cbrt(static_cast<double>(n) / 2.0));
    const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    cell_ = ext / cells * (1.0 + 1e-9) + 1e-12;
    for (int d = 0; d < 3; ++d) dims_[d] = static_cast<int>((hi[d] - lo[d]) / cell_) + 1;
    cells_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2], {});
    for (std::size_t t = 0; t < n; ++t) {
      std::array<int, 3> a{}, b{};
      for (int d = 0; d < 3; ++d) {
        double mn = 1e300, mx = -1e300;
        for (int k = 0; k < 4; ++k) {
          mn = std::min(mn, verts_[t][k][d]);
          mx = std::max(mx, verts_[t][k][d]);
        }
        a[d] = cellOf(mn, d);
        b[d] = cellOf(mx, d);
      }
      for (int z = a[2]; z <= b[2]; ++z)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int x = a[0]; x <= b[0]; ++x)
            cells_[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x].push_back(
                static_cast<std::uint32_t>(t));
    }
  }

  [[nodiscard]] std::size_t size() const { return verts_.size(); }
  [[nodiscard]] const std::array<Vec3, 4>& tet(std::size_t t) const { return verts_[t]; }
  [[nodiscard]] int depth(std::size_t t) const { return depth_[t]; }

  /// Smallest barycentric coordinate of p in sub-tet t (>= 0 inside).
  [[nodiscard]] double minBarycentric(std::size_t t, const Vec3& p) const {
    const auto& v = verts_[t];
    const double vol = det3(sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
    const double b0 = det3(sub(v[1], p), sub(v[2], p), sub(v[3], p)) / vol;
    const double b1 = det3(sub(p, v[0]), sub(v[2], v[0]), sub(v[3], v[0])) / vol;
    const double b2 = det3(sub(v[1], v[0]), sub(p, v[0]), sub(v[3], v[0])) / vol;
    const double b3 = det3(sub(v[1], v[0]), sub(v[2], v[0]), sub(p, v[0])) / vol;
    return std::min({b0, b1, b2, b3});
  }

  /// Sub-tets whose closed interior (barycentric >= -tol) contains p.
  [[nodiscard]] std::vector<std::uint32_t> containing(const Vec3& p, double tol = 0.0) const {
    std::vector<std::uint32_t> out;
    if (verts_.empty()) return out;
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d) {
      const double f = (p[d] - lo_[d]) / cell_;
      if (f < 0 || f >= dims_[d]) return out;
      c[d] = static_cast<int>(f);
    }
    for (std::uint32_t t :
         cells_[(static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0]]) {
      if (minBarycentric(t, p) >= -tol) out.push_back(t);
    }
    return out;
  }

  /// Sub-tet candidates whose bounding-box cells overlap the box [lo, hi] (may repeat).
  template <typename F>
  void forEachNear(const Vec3& lo, const Vec3& hi, F&& f) const {
    if (verts_.empty()) return;
    std::array<int, 3> a{}, b{};
    for (int d = 0; d < 3; ++d) {
      a[d] = std::clamp(static_cast<int>(std::floor((lo[d] - lo_[d]) / cell_)), 0, dims_[d] - 1);
      b[d] = std::clamp(static_cast<int>(std::floor((hi[d] - lo_[d]) / cell_)), 0, dims_[d] - 1);
    }
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x)
          for (std::uint32_t t :
               cells_[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x])
            f(t);
  }

 private:
  int cellOf(double x, int d) const {
    return std::clamp(static_cast<int>((x - lo_[d]) / cell_), 0, dims_[d] - 1);
  }
  std::vector<std::array<Vec3, 4>> verts_;
  std::vector<std::uint8_t> depth_;
  Vec3 lo_{};
  double cell_ = 1.0;
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<std::vector<std::uint32_t>> cells_;
};

/// Volume of a sub-tet mesh as the plain sum of its tets' signed volumes.
inline double sumOfSubTetVolumes(const core::SubTetMesh& m) {
  double v = 0.0;
  for (const auto& t : m.tets) {
    auto p = [&](int k) {
      return Vec3{m.points[3 * t[k]], m.points[3 * t[k] + 1], m.points[3 * t[k] + 2]};
    };
    v += core::signedVolume(p(0), p(1), p(2), p(3));
  }
  return v;
}

// ---- surfaces -----------------------------------------------------------------------------------

inline Vec3 surfacePoint(const core::SurfaceMesh& s, std::uint32_t i) {
  return {s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
}

/// Signed volume enclosed by an oriented triangle surface (divergence theorem: sum of the
/// tetrahedra spanned by each triangle and a reference point, here the first point for accuracy).
inline double enclosedVolume(const core::SurfaceMesh& s) {
  if (s.triangles.empty()) return 0.0;
  const Vec3 o = surfacePoint(s, s.triangles[0][0]);
  double v = 0.0;
  for (const auto& t : s.triangles) {
    v += det3(sub(surfacePoint(s, t[0]), o), sub(surfacePoint(s, t[1]), o),
              sub(surfacePoint(s, t[2]), o)) /
         6.0;
  }
  return v;
}

inline double triangleArea(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * norm(cross(sub(b, a), sub(c, a)));
}

inline double surfaceArea(const core::SurfaceMesh& s) {
  double a = 0.0;
  for (const auto& t : s.triangles) {
    a += triangleArea(surfacePoint(s, t[0]), surfacePoint(s, t[1]), surfacePoint(s, t[2]));
  }
  return a;
}

/// Closedness of an oriented surface that may have T-junctions (a big visible face beside small
/// ones): every triangle edge is cut at the surface points lying on it, and each elementary
/// directed segment (a, b) must occur as often as (b, a) (the boundary of the 2-chain is zero).
/// Returns the number of unbalanced elementary segments (0 for a closed surface); `nonManifold`
/// counts elementary edges used by more than two triangles (legal where two sub-tets touch only
/// along an edge).
inline std::size_t unbalancedEdges(const core::SurfaceMesh& s, std::size_t* nonManifold = nullptr) {
  const std::size_t np = s.points.size() / 3;
  if (np == 0) return 0;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  double meanEdge = 0.0;
  for (std::size_t i = 0; i < np; ++i) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], s.points[3 * i + d]);
      hi[d] = std::max(hi[d], s.points[3 * i + d]);
    }
  }
  for (const auto& t : s.triangles) {
    meanEdge += norm(sub(surfacePoint(s, t[1]), surfacePoint(s, t[0])));
  }
  meanEdge /= std::max<std::size_t>(1, s.triangles.size());
  const double cell = std::max(meanEdge, 1e-9);
  auto key = [&](const Vec3& p) {
    return std::array<std::int64_t, 3>{
        static_cast<std::int64_t>(std::floor((p[0] - lo[0]) / cell)),
        static_cast<std::int64_t>(std::floor((p[1] - lo[1]) / cell)),
        static_cast<std::int64_t>(std::floor((p[2] - lo[2]) / cell))};
  };
  std::map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>> grid;
  for (std::uint32_t i = 0; i < np; ++i) grid[key(surfacePoint(s, i))].push_back(i);
  const double scaleLen = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-9});
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> count;
  for (const auto& t : s.triangles) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t ia = t[e], ib = t[(e + 1) % 3];
      const Vec3 a = surfacePoint(s, ia), b = surfacePoint(s, ib);
      const Vec3 ab = sub(b, a);
      const double len2 = dot(ab, ab);
      std::vector<std::pair<double, std::uint32_t>> cuts{{0.0, ia}, {1.0, ib}};
      const auto ka = key(a), kb = key(b);
      std::array<std::int64_t, 3> k0{}, k1{};
      for (int d = 0; d < 3; ++d) {
        k0[d] = std::min(ka[d], kb[d]) - 1;
        k1[d] = std::max(ka[d], kb[d]) + 1;
      }
      for (auto z = k0[2]; z <= k1[2]; ++z)
        for (auto y = k0[1]; y <= k1[1]; ++y)
          for (auto x = k0[0]; x <= k1[0]; ++x) {
            auto it = grid.find({x, y, z});
            if (it == grid.end()) continue;
            for (std::uint32_t i : it->second) {
              if (i == ia || i == ib) continue;
              const Vec3 p = surfacePoint(s, i);
              const double u = dot(sub(p, a), ab) / len2;
              if (u <= 1e-12 || u >= 1 - 1e-12) continue;
              if (norm(sub(p, add(a, scale(ab, u)))) < 1e-10 * scaleLen) cuts.push_back({u, i});
            }
          }
      std::sort(cuts.begin(), cuts.end());
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        ++count[{cuts[k].second, cuts[k + 1].second}];
      }
    }
  }
  std::size_t bad = 0, nm = 0;
  for (const auto& [e, c] : count) {
    auto it = count.find({e.second, e.first});
    const int back = it == count.end() ? 0 : it->second;
    if (back != c) ++bad;
    if (c + back > 2 && e.first < e.second) ++nm;
  }
  if (nonManifold != nullptr) *nonManifold = nm;
  return bad;
}

/// Ray/triangle crossing (Moller-Trumbore). Returns 1 for a clean crossing at t > 0, 0 for a miss
/// and -1 when the hit is too close to an edge or the ray grazes the plane (the caller picks
/// another direction).
inline int rayCrossesTriangle(const Vec3& o, const Vec3& dir, const Vec3& a, const Vec3& b,
                              const Vec3& c, double edgeTol) {
  const Vec3 e1 = sub(b, a), e2 = sub(c, a);
  const Vec3 pv = cross(dir, e2);
  const double det = dot(e1, pv);
  const double scaleDet = norm(e1) * norm(e2) * norm(dir);
  const Vec3 tv = sub(o, a);
  if (std::abs(det) <= 1e-12 * scaleDet) {
    // Parallel: a miss unless the ray lies in the triangle's plane close by.
    const Vec3 n = cross(e1, e2);
    return std::abs(dot(tv, n)) <= 1e-12 * norm(n) * (norm(tv) + 1.0) ? -1 : 0;
  }
  const double u = dot(tv, pv) / det;
  const Vec3 qv = cross(tv, e1);
  const double v = dot(dir, qv) / det;
  const double t = dot(e2, qv) / det;
  if (u < -edgeTol || v < -edgeTol || u + v > 1 + edgeTol) return 0;
  if (u < edgeTol || v < edgeTol || u + v > 1 - edgeTol) return t > 0 ? -1 : 0;
  if (std::abs(t) < 1e-12) return -1;
  return t > 0 ? 1 : 0;
}

/// Number of crossings of the ray (o, dir) with the surface, or -1 when a hit was degenerate.
inline int rayCrossings(const core::SurfaceMesh& s, const Vec3& o, const Vec3& dir) {
  int n = 0;
  for (const auto& t : s.triangles) {
    const int r = rayCrossesTriangle(o, dir, surfacePoint(s, t[0]), surfacePoint(s, t[1]),
                                     surfacePoint(s, t[2]), 1e-7);
    if (r < 0) return -1;
    n += r;
  }
  return n;
}

/// Outward unit normal of face f (opposite vertex f) of the tet v.
inline Vec3 outwardNormal(const std::array<Vec3, 4>& v, int f, std::array<Vec3, 3>* tri) {
  std::array<Vec3, 3> q{v[(f + 1) % 4], v[(f + 2) % 4], v[(f + 3) % 4]};
  Vec3 n = cross(sub(q[1], q[0]), sub(q[2], q[0]));
  if (dot(n, sub(v[f], q[0])) > 0) {
    n = scale(n, -1.0);
    std::swap(q[1], q[2]);
  }
  if (tri != nullptr) *tri = q;
  return scale(n, 1.0 / norm(n));
}

/// Brute-force exposure of one sub-tet face (paper §2.1: a face is visible iff it is not covered
/// by the union of the other remaining sub-tets). The face at depth `depth` is cut by midpoint
/// subdivision, level by level down to dMax, so that every piece is a face of the finest level
/// (red refinement restricted to a face is the midpoint subdivision of the triangle, the same from
/// both sides of a shared face). A piece is tested by its centroid nudged outward: if that point
/// lies in a remaining sub-tet no deeper than the piece, the whole piece is covered (faces of a
/// coarser cell are unions of finer ones); if it lies in a deeper one, subdivide; if in none at
/// dMax, the piece is exposed. Returns the exposed area.
inline double exposedArea(const SubTetIndex& idx, std::size_t self, const std::array<Vec3, 3>& tri,
                          const Vec3& n, int depth, int dMax, double nudge) {
  const Vec3 cen = scale(add(add(tri[0], tri[1]), tri[2]), 1.0 / 3.0);
  const Vec3 q = add(cen, scale(n, nudge));
  for (std::uint32_t t : idx.containing(q)) {
    if (t != self && idx.depth(t) <= depth) return 0.0;
  }
  if (depth >= dMax) return triangleArea(tri[0], tri[1], tri[2]);
  const Vec3 m01 = lerp(tri[0], tri[1], 0.5), m12 = lerp(tri[1], tri[2], 0.5),
             m20 = lerp(tri[2], tri[0], 0.5);
  const std::array<std::array<Vec3, 3>, 4> kids{
      {{tri[0], m01, m20}, {m01, tri[1], m12}, {m20, m12, tri[2]}, {m12, m20, m01}}};
  double a = 0.0;
  for (const auto& k : kids) a += exposedArea(idx, self, k, n, depth + 1, dMax, nudge * 0.5);
  return a;
}

}  // namespace tetdrill::oracle
