// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/surface_shading.h"

#include "tetdrill/core/mix64.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/vec3.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <utility>

namespace tetdrill::render {

namespace {

struct PointKey {
  double x, y, z;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    // Adding +0.0 turns -0.0 into +0.0: equal keys must hash equally.
    const double c[3] = {k.x + 0.0, k.y + 0.0, k.z + 0.0};
    std::uint64_t h[3];
    std::memcpy(h, c, sizeof h);
    // Lattice points have mostly zero low mantissa bits and the tables mask the low bits: each
    // word goes through a full 64-bit mixer.
    using core::mix64;
    return static_cast<std::size_t>(mix64(mix64(mix64(h[0]) ^ h[1]) ^ h[2]));
  }
};

}  // namespace

// Points are merged exactly first (a sub-tet vertex shared by several roots appears once per
// root in appendVisibleTriangles' output). Every triangle corner then gets the area-weighted mean
// of the normals of the triangles around its vertex that lie within kFeatureAngleDeg of its own
// triangle (so the cube's edges stay sharp); corners are unshared (3 per triangle) so that no
// splitting bookkeeping is needed.
std::vector<float> smoothedCornerNormals(const core::SurfaceMesh& s) {
  const std::size_t nIn = s.points.size() / 3;
  std::unordered_map<PointKey, std::uint32_t, PointKeyHash> ids;
  ids.reserve(nIn);
  std::vector<std::uint32_t> remap(nIn);
  for (std::size_t i = 0; i < nIn; ++i) {
    const PointKey k{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
    remap[i] = ids.try_emplace(k, static_cast<std::uint32_t>(ids.size())).first->second;
  }
  const std::size_t nv = ids.size();
  const std::size_t nt = s.triangles.size();
  // Area-weighted face normals and their unit versions.
  std::vector<std::array<double, 3>> fn(nt), un(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = s.triangles[t];
    const double* a = &s.points[3 * tri[0]];
    const double* b = &s.points[3 * tri[1]];
    const double* c = &s.points[3 * tri[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    fn[t] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double l = std::sqrt(fn[t][0] * fn[t][0] + fn[t][1] * fn[t][1] + fn[t][2] * fn[t][2]);
    un[t] = l > 0.0 ? std::array<double, 3>{fn[t][0] / l, fn[t][1] / l, fn[t][2] / l}
                    : std::array<double, 3>{0.0, 0.0, 0.0};
  }
  // Triangles around each vertex (CSR).
  std::vector<std::uint32_t> start(nv + 1, 0), around(3 * nt);
  for (const auto& tri : s.triangles)
    for (std::uint32_t v : tri) ++start[remap[v] + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < nt; ++t)
    for (std::uint32_t v : s.triangles[t]) around[fill[remap[v]]++] = static_cast<std::uint32_t>(t);

  const double cosFeature = std::cos(kFeatureAngleDeg * M_PI / 180.0);
  std::vector<float> out(9 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = s.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::size_t corner = 3 * t + k;
      const std::uint32_t v = remap[tri[k]];
      double n[3] = {0.0, 0.0, 0.0};
      for (std::uint32_t i = start[v]; i < start[v + 1]; ++i) {
        const std::uint32_t u = around[i];
        if (un[u][0] * un[t][0] + un[u][1] * un[t][1] + un[u][2] * un[t][2] < cosFeature) continue;
        for (int d = 0; d < 3; ++d) n[d] += fn[u][d];
      }
      double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (l <= 0.0) {
        for (int d = 0; d < 3; ++d) n[d] = un[t][d];
        l = 1.0;
      }
      for (double& x : n) x /= l;
      for (int d = 0; d < 3; ++d) out[3 * corner + d] = static_cast<float>(n[d]);
    }
  }
  return out;
}

void SurfaceShading::setRoots(const core::HierarchicalMesh& mesh) {
  smooth_ = std::make_shared<core::SmoothProjector>(mesh, eroded_);
  clearRim();
  const core::TetMesh& m = mesh.rootMesh();
  const std::size_t n = m.numTets();
  // The roots around each root-mesh vertex (rootsSharing).
  rootVerts_.resize(n);
  vertexRootStart_.assign(m.numPoints() + 1, 0);
  for (std::size_t r = 0; r < n; ++r) {
    for (int j = 0; j < 4; ++j) {
      rootVerts_[r][j] = m.tets[r][j];
      ++vertexRootStart_[m.tets[r][j] + 1];
    }
  }
  for (std::size_t v = 0; v < m.numPoints(); ++v) vertexRootStart_[v + 1] += vertexRootStart_[v];
  vertexRoots_.resize(vertexRootStart_.back());
  {
    std::vector<std::uint32_t> fill(vertexRootStart_.begin(), vertexRootStart_.end() - 1);
    for (std::size_t r = 0; r < n; ++r)
      for (int j = 0; j < 4; ++j)
        vertexRoots_[fill[m.tets[r][j]]++] = static_cast<std::uint32_t>(r);
  }
  rootPts_.resize(n);
  for (std::size_t r = 0; r < n; ++r)
    for (int j = 0; j < 4; ++j) rootPts_[r][j] = m.point(m.tets[r][j]);
  leafSize_.assign(n, 0.0);
  double maxLeaf = 0.0;
  const double levels = std::ldexp(1.0, std::clamp(mesh.params().dMax, 0, 30));
  for (std::size_t r = 0; r < n; ++r) {
    double longest = 0.0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        double d2 = 0.0;
        for (int k = 0; k < 3; ++k)
          d2 += (rootPts_[r][a][k] - rootPts_[r][b][k]) * (rootPts_[r][a][k] - rootPts_[r][b][k]);
        longest = std::max(longest, std::sqrt(d2));
      }
    leafSize_[r] = longest / levels;
    maxLeaf = std::max(maxLeaf, leafSize_[r]);
  }
  if (maxLeaf != maxLeafSize_) {
    maxLeafSize_ = maxLeaf;
    if (!eroded_.empty()) rebuildGrid();
  }
  const core::Adjacency& adj = mesh.adjacency();
  boundaryFaceOf_.assign(4 * n, -1);
  struct Face {
    std::uint32_t root;
    int f;
    std::array<double, 3> areaNormal, unit;
  };
  std::vector<Face> faces;
  for (std::size_t r = 0; r < n; ++r) {
    for (int f = 0; f < 4; ++f) {
      if (adj.faces[r][f].tet != core::kNoTet) continue;
      // Outward: away from the vertex opposite the face (roots are positively oriented).
      int k[3], c = 0;
      for (int j = 0; j < 4; ++j)
        if (j != f) k[c++] = j;
      const core::Vec3& a = rootPts_[r][k[0]];
      const core::Vec3& b = rootPts_[r][k[1]];
      const core::Vec3& d = rootPts_[r][k[2]];
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
      std::array<double, 3> nn = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                                  u[0] * v[1] - u[1] * v[0]};
      const core::Vec3& o = rootPts_[r][f];
      if (nn[0] * (o[0] - a[0]) + nn[1] * (o[1] - a[1]) + nn[2] * (o[2] - a[2]) > 0.0)
        for (double& x : nn) x = -x;
      const double l = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
      std::array<double, 3> un{0.0, 0.0, 0.0};
      if (l > 0.0) un = {nn[0] / l, nn[1] / l, nn[2] / l};
      boundaryFaceOf_[4 * r + f] = static_cast<std::int32_t>(faces.size());
      faces.push_back({static_cast<std::uint32_t>(r), f, nn, un});
    }
  }
  // The simplices of each root on the original surface (rim corners lie on them): only roots
  // with a vertex on it can have one.
  {
    std::vector<std::uint8_t> onSurface(m.numPoints(), 0);
    for (const Face& fc : faces)
      for (int j = 0; j < 4; ++j)
        if (j != fc.f) onSurface[m.tets[fc.root][j]] = 1;
    rimSimplices_.assign(n, 0);
    for (std::size_t r = 0; r < n; ++r) {
      bool any = false;
      for (int j = 0; j < 4; ++j) any = any || onSurface[m.tets[r][j]] != 0;
      if (!any) continue;
      for (unsigned sx = 1; sx < 15; ++sx) {
        const auto root = static_cast<std::uint32_t>(r);
        if (smooth_->constraintOfSimplex(root, static_cast<std::uint8_t>(sx)).planes > 0)
          rimSimplices_[r] |= static_cast<std::uint16_t>(1u << sx);
      }
    }
  }
  // Boundary faces around each mesh vertex (CSR).
  std::vector<std::uint32_t> start(m.numPoints() + 1, 0);
  for (const Face& fc : faces)
    for (int j = 0; j < 4; ++j)
      if (j != fc.f) ++start[m.tets[fc.root][j] + 1];
  for (std::size_t v = 0; v < m.numPoints(); ++v) start[v + 1] += start[v];
  std::vector<std::uint32_t> around(start.back()), fill(start.begin(), start.end() - 1);
  for (std::uint32_t i = 0; i < faces.size(); ++i)
    for (int j = 0; j < 4; ++j)
      if (j != faces[i].f) around[fill[m.tets[faces[i].root][j]]++] = i;
  const double cosFeature = std::cos(kFeatureAngleDeg * M_PI / 180.0);
  boundaryNormals_.assign(faces.size(), {});
  for (std::uint32_t i = 0; i < faces.size(); ++i) {
    const Face& fc = faces[i];
    for (int j = 0; j < 4; ++j) {
      if (j == fc.f) continue;
      const std::uint32_t v = m.tets[fc.root][j];
      double sum[3] = {0.0, 0.0, 0.0};
      for (std::uint32_t q = start[v]; q < start[v + 1]; ++q) {
        const Face& o = faces[around[q]];
        if (o.unit[0] * fc.unit[0] + o.unit[1] * fc.unit[1] + o.unit[2] * fc.unit[2] < cosFeature)
          continue;
        for (int d = 0; d < 3; ++d) sum[d] += o.areaNormal[d];
      }
      const double l = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
      for (int d = 0; d < 3; ++d)
        boundaryNormals_[i][j][d] = static_cast<float>(l > 0.0 ? sum[d] / l : fc.unit[d]);
    }
  }
}

void SurfaceShading::beginRoot(std::uint32_t root) const {
  newNormalCache();
  newExactCache();
  minBand_ = leafSize_[root];
}

void SurfaceShading::cornerNormals(const core::VisibleTriangle& t, float out[9]) const {
  shadeCorners<false>(t, out, nullptr);
}

void SurfaceShading::cornerNormals(const core::VisibleTriangle& t, float out[9],
                                   CornerMemo* const memo[3]) const {
  shadeCorners<true>(t, out, memo);
}

template <bool kMemo>
void SurfaceShading::shadeCorners(const core::VisibleTriangle& t, float out[9],
                                  CornerMemo* const memo[3]) const {
  if (!t.onBoundary && smoothOn_ && smooth_ && rimFromCutFaces_) {
    if constexpr (kMemo) {
      // noteRimCorners(t, memo) does nothing for a root with no simplex on the original surface
      // or when every memo has seen the current rim set: the call only where it may note one.
      const std::uint16_t on = t.root < rimSimplices_.size() ? rimSimplices_[t.root] : 0;
      if (on != 0 &&
          (memo[0]->rimGeneration != rimGeneration_ || memo[1]->rimGeneration != rimGeneration_ ||
           memo[2]->rimGeneration != rimGeneration_)) {
        noteRimCorners(t, memo);
      }
    } else {
      noteRimCorners(t);
    }
  }
  const auto& c = t.corners;
  if constexpr (kMemo) {
    // A cut triangle whose three corners take their capsule normals alone (CornerMemo::unit):
    // the normals below, bit for bit, without the face normal.
    if (!t.onBoundary && !eroded_.empty()) {
      bool unit = true;
      for (int k = 0; k < 3; ++k) {
        CornerMemo& m = *memo[k];
        if (m.capsules != eroded_.size()) updateMemoNormal(m, c[k]);
        unit = unit && m.unit;
      }
      if (unit) {
        for (int k = 0; k < 3; ++k) std::memcpy(&out[3 * k], memo[k]->shown, sizeof memo[k]->shown);
        return;
      }
    }
  }
  const double u[3] = {c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]};
  const double v[3] = {c[2][0] - c[0][0], c[2][1] - c[0][1], c[2][2] - c[0][2]};
  double fn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double fl = std::sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
  if (fl > 0.0)
    for (double& x : fn) x /= fl;
  int face = -1;
  if (t.onBoundary) {
    // The root face holding the triangle: the vertex slot with zero weight at all corners.
    for (int j = 0; j < 4 && face < 0; ++j)
      if (t.bary[0][j] == 0.0 && t.bary[1][j] == 0.0 && t.bary[2][j] == 0.0) face = j;
  }
  const std::int32_t bf = face >= 0 ? boundaryFaceOf_[4 * std::size_t{t.root} + face] : -1;
  for (int k = 0; k < 3; ++k) {
    double n[3] = {fn[0], fn[1], fn[2]};
    if (bf >= 0) {
      const auto& bn = boundaryNormals_[static_cast<std::size_t>(bf)];
      n[0] = n[1] = n[2] = 0.0;
      for (int j = 0; j < 4; ++j) {
        if (j == face) continue;
        for (int d = 0; d < 3; ++d) n[d] += t.bary[k][j] * bn[j][d];
      }
    } else if (!eroded_.empty()) {
      // The capsule normal of the exact corner: per extraction (cachedCapsuleNormal), or once
      // in the corner's memo.
      const double* hn = nullptr;
      double hw = 0.0;
      if constexpr (kMemo) {
        CornerMemo& m = *memo[k];
        if (m.capsules != eroded_.size()) updateMemoNormal(m, c[k]);
        if (m.unit) {  // the blend and normalisation below, done once (CornerMemo::unit)
          std::memcpy(&out[3 * k], m.shown, sizeof m.shown);
          continue;
        }
        hw = m.weight;
        hn = m.normal;
      } else {
        const ExactNormal& h = cachedCapsuleNormal(c[k]);
        hw = h.weight;
        hn = h.normal;
      }
      if (hw > 0.0)
        for (int d = 0; d < 3; ++d) n[d] = (1.0 - hw) * fn[d] + hw * hn[d];
    }
    double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (l <= 1e-12) {
      for (int d = 0; d < 3; ++d) n[d] = fn[d];
      l = 1.0;
    }
    for (int d = 0; d < 3; ++d) out[3 * k + d] = static_cast<float>(n[d] / l);
  }
}

core::VisibleTriangle SurfaceShading::triangleOfRoot(
    std::uint32_t r, const std::array<const double*, 3>& corners) const {
  const auto& p = rootPts_[r];
  const double e[3][3] = {{p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]},
                          {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]},
                          {p[3][0] - p[0][0], p[3][1] - p[0][1], p[3][2] - p[0][2]}};
  auto det = [](const double* a, const double* b, const double* c) {
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
  };
  const double vol = det(e[0], e[1], e[2]);
  const double tol = 1e-9;
  core::VisibleTriangle t;
  t.root = r;
  t.cell = 0;
  for (int k = 0; k < 3; ++k) {
    const double* x = corners[k];
    for (int d = 0; d < 3; ++d) t.corners[k][d] = x[d];
    const double q[3] = {x[0] - p[0][0], x[1] - p[0][1], x[2] - p[0][2]};
    const double b1 = vol != 0.0 ? det(q, e[1], e[2]) / vol : 0.0;
    const double b2 = vol != 0.0 ? det(e[0], q, e[2]) / vol : 0.0;
    const double b3 = vol != 0.0 ? det(e[0], e[1], q) / vol : 0.0;
    t.bary[k] = {1.0 - b1 - b2 - b3, b1, b2, b3};
  }
  t.onBoundary = false;
  for (int j = 0; j < 4; ++j) {
    if (std::abs(t.bary[0][j]) < tol && std::abs(t.bary[1][j]) < tol &&
        std::abs(t.bary[2][j]) < tol && boundaryFaceOf_[4 * std::size_t{r} + j] >= 0) {
      for (auto& b : t.bary) b[j] = 0.0;
      t.onBoundary = true;
      break;
    }
  }
  return t;
}

[[gnu::always_inline]] inline void SurfaceShading::foldCapsuleNormal(const double* x,
                                                                     std::uint32_t id,
                                                                     double minBand, double& best,
                                                                     double& bestW,
                                                                     double* n) const {
  const core::Capsule& c = eroded_[id];
  // Full weight up to one band outside the capsule (where the vertices of kept limit
  // sub-tets lie), fading to 0 across a second band.
  const double band = std::max(c.radius * kSphereBand + kSphereBandMm, minBand);
  const double reach = c.radius + 2.0 * band;
  // Skipped without changing the result: the distance to the axis is at least the distance
  // to its midpoint minus half its length, so such a capsule is beyond reach (margin 1e-6 mm
  // for rounding).
  const auto& bd = erodedBounds_[id];
  const double mx = x[0] - bd[0], my = x[1] - bd[1], mz = x[2] - bd[2];
  const double lim = reach + bd[3] + 1e-6;
  if (mx * mx + my * my + mz * mz > lim * lim) return;
  double ab[3], ax[3];
  double len2 = 0.0, t = 0.0;
  for (int k = 0; k < 3; ++k) {
    ab[k] = c.b[k] - c.a[k];
    ax[k] = x[k] - c.a[k];
    len2 += ab[k] * ab[k];
    t += ab[k] * ax[k];
  }
  t = len2 > 0.0 ? std::clamp(t / len2, 0.0, 1.0) : 0.0;
  double d[3], dist2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    d[k] = c.a[k] + t * ab[k] - x[k];  // towards the axis: out of the material
    dist2 += d[k] * d[k];
  }
  if (dist2 > reach * reach || dist2 < 1e-18) return;
  const double dist = std::sqrt(dist2);
  const double w = std::clamp((reach - dist) / band, 0.0, 1.0);
  // The capsule whose surface the vertex is closest to (largest dist/r) made the cut; the first
  // of equal ones (capsules in the order they came).
  const double score = w + dist / c.radius;
  if (score > best) {
    best = score;
    bestW = w;
    for (int k = 0; k < 3; ++k) n[k] = d[k] / dist;
  }
}

[[gnu::always_inline]] inline double SurfaceShading::capsuleNormalScored(const double* x, double* n,
                                                                         double& best) const {
  best = -1.0;
  const auto it = erodedGrid_.find(cellKey(static_cast<long long>(std::floor(x[0] / gridCell_)),
                                           static_cast<long long>(std::floor(x[1] / gridCell_)),
                                           static_cast<long long>(std::floor(x[2] / gridCell_))));
  if (it == erodedGrid_.end()) return 0.0;
  double bestW = 0.0;
  for (std::uint32_t id : it->second) foldCapsuleNormal(x, id, minBand_, best, bestW, n);
  return best < 0.0 ? 0.0 : bestW;
}

double SurfaceShading::capsuleNormal(const double* x, double* n) const {
  double best = -1.0;
  return capsuleNormalScored(x, n, best);
}

void SurfaceShading::setShownNormal(CornerMemo& m) {
  // shadeCorners' blend (1 - w) fn + w hn with w = 1: +-0 + hn, which is hn exactly where no
  // component of hn is 0 (the sign of a zero would follow fn); then the same normalisation.
  m.unit = false;
  if (!(m.weight == 1.0) || m.normal[0] == 0.0 || m.normal[1] == 0.0 || m.normal[2] == 0.0) return;
  const double* n = m.normal;
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (l <= 1e-12) return;
  for (int d = 0; d < 3; ++d) m.shown[d] = static_cast<float>(n[d] / l);
  m.unit = true;
}

void SurfaceShading::updateMemoNormal(CornerMemo& m, const core::Vec3& x) const {
  const auto count = static_cast<std::uint32_t>(eroded_.size());
  if (m.capsules == 0 || m.capsules > count) {  // none yet, or capsules were removed since
    m.weight = capsuleNormalScored(x.data(), m.normal, m.best);
    m.capsules = count;
    setShownNormal(m);
    return;
  }
  // The capsules within reach of x are all in its grid cell's list, in the order they came (a
  // capsule appears there once, or twice where two cells share a key: a second turn changes
  // nothing); those from m.capsules on take their turns after the ones already seen.
  const auto it = erodedGrid_.find(cellKey(static_cast<long long>(std::floor(x[0] / gridCell_)),
                                           static_cast<long long>(std::floor(x[1] / gridCell_)),
                                           static_cast<long long>(std::floor(x[2] / gridCell_))));
  if (it != erodedGrid_.end()) {
    const std::vector<std::uint32_t>& ids = it->second;
    std::size_t from = ids.size();
    while (from > 0 && ids[from - 1] >= m.capsules) --from;
    for (std::size_t i = from; i < ids.size(); ++i)
      foldCapsuleNormal(x.data(), ids[i], minBand_, m.best, m.weight, m.normal);
  }
  m.capsules = count;
  setShownNormal(m);
}

void SurfaceShading::newNormalCache() const {
  if (normalSlots_.empty()) {
    normalSlots_.resize(4096);
    normalStamp_.assign(4096, 0);
  }
  if (++normalGen_ == 0) {  // wrapped: really clear once
    std::fill(normalStamp_.begin(), normalStamp_.end(), 0);
    normalGen_ = 1;
  }
  normalCount_ = 0;
}

void SurfaceShading::newExactCache() const {
  if (++exactGen_ == 0) {  // wrapped: really clear once
    for (ExactNormal& e : exactSlots_) e.stamp = 0;
    exactGen_ = 1;
  }
  exactCount_ = 0;
}

SurfaceShading::CachedNormal& SurfaceShading::cacheSlot(const core::Vec3& x) const {
  if (2 * (normalCount_ + 1) > normalSlots_.size()) growNormalCache();
  const std::size_t mask = normalSlots_.size() - 1;
  std::size_t i = PointKeyHash{}(PointKey{x[0], x[1], x[2]}) & mask;
  while (normalStamp_[i] == normalGen_) {
    if (normalSlots_[i].x == x) return normalSlots_[i];
    i = (i + 1) & mask;
  }
  normalStamp_[i] = normalGen_;
  CachedNormal& e = normalSlots_[i];
  e = CachedNormal{};
  e.x = x;
  ++normalCount_;
  return e;
}

namespace {

/// The slot hash of cachedCapsuleNormal's table: the top bits of one golden-ratio product (they
/// depend on every bit of the key, and lattice points differ in their high mantissa bits).
/// -0.0 hashes as +0.0 (the keys compare equal).
[[gnu::always_inline]] inline std::uint64_t exactKeyWord(const core::Vec3& x) {
  const double c[3] = {x[0] + 0.0, x[1] + 0.0, x[2] + 0.0};
  std::uint64_t b[3];
  std::memcpy(b, c, sizeof b);
  return (b[0] ^ std::rotl(b[1], 21) ^ std::rotl(b[2], 42)) * 0x9E3779B97F4A7C15ull;
}

}  // namespace

const SurfaceShading::ExactNormal& SurfaceShading::cachedCapsuleNormal(const core::Vec3& x) const {
  if (2 * (exactCount_ + 1) > exactSlots_.size()) growExactCache();
  const std::size_t mask = exactSlots_.size() - 1;
  std::size_t i = static_cast<std::size_t>(exactKeyWord(x) >> exactShift_);
  for (;; i = (i + 1) & mask) {
    ExactNormal& e = exactSlots_[i];
    if (e.stamp != exactGen_) {
      // The first corner of its position in this extraction: as the shared table did it, the
      // normal is computed at the asking corner.
      e.stamp = exactGen_;
      e.x[0] = x[0];
      e.x[1] = x[1];
      e.x[2] = x[2];
      e.weight = capsuleNormal(x.data(), e.normal);
      ++exactCount_;
      return e;
    }
    if (e.x[0] == x[0] && e.x[1] == x[1] && e.x[2] == x[2]) return e;
  }
}

void SurfaceShading::growExactCache() const {
  std::vector<ExactNormal> old;
  old.swap(exactSlots_);
  const std::uint32_t gen = exactGen_;
  const std::size_t size = old.empty() ? 4096 : 2 * old.size();
  exactSlots_.assign(size, ExactNormal{});
  exactShift_ = 64 - std::countr_zero(size);
  exactGen_ = 1;
  exactCount_ = 0;
  const std::size_t mask = size - 1;
  for (const ExactNormal& o : old) {
    if (o.stamp != gen || gen == 0) continue;
    const core::Vec3 x{o.x[0], o.x[1], o.x[2]};
    std::size_t i = static_cast<std::size_t>(exactKeyWord(x) >> exactShift_);
    while (exactSlots_[i].stamp == exactGen_) i = (i + 1) & mask;
    exactSlots_[i] = o;
    exactSlots_[i].stamp = exactGen_;
    ++exactCount_;
  }
}

void SurfaceShading::growNormalCache() const {
  std::vector<CachedNormal> old;
  std::vector<std::uint32_t> oldStamp;
  old.swap(normalSlots_);
  oldStamp.swap(normalStamp_);
  normalSlots_.resize(2 * old.size());
  normalStamp_.assign(2 * old.size(), 0);
  const std::uint32_t gen = normalGen_;
  newNormalCache();
  const std::size_t mask = normalSlots_.size() - 1;
  for (std::size_t j = 0; j < old.size(); ++j) {
    if (oldStamp[j] != gen) continue;
    std::size_t i = PointKeyHash{}(PointKey{old[j].x[0], old[j].x[1], old[j].x[2]}) & mask;
    while (normalStamp_[i] == normalGen_) i = (i + 1) & mask;
    normalStamp_[i] = normalGen_;
    normalSlots_[i] = old[j];
    ++normalCount_;
  }
}

}  // namespace tetdrill::render
