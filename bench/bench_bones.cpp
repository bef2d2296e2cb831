// SPDX-License-Identifier: AGPL-3.0-or-later
// Real bones in bench_erosion (bench_bones.h): the bone region queries, the mesh-clipped exact
// reference, and the case read from a mesh file.
#include "bench_bones.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#ifdef TETDRILL_BENCH_HAS_IO
#include <filesystem>

#include "tetdrill/io/mesh_files.h"
#endif

namespace tetdrill::bench {

BoneRegion::BoneRegion(const core::TetMesh& mesh, const Vec3& lo, const Vec3& hi, double reach)
    : lo_(lo), hi_(hi), reach_(reach) {
  for (int d = 0; d < 3; ++d) dims_[d] = static_cast<int>((hi_[d] - lo_[d]) / cell_) + 1;
  const std::size_t n = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  tetCells_.resize(n);
  triCells_.resize(n);
  // Items whose box (dilated by `pad`) overlaps the region, binned on every cell they overlap.
  auto bin = [this](const Vec3* v, int count, double pad,
                    std::vector<std::vector<std::uint32_t>>& cells, std::uint32_t id) {
    std::array<int, 3> a{}, b{};
    for (int d = 0; d < 3; ++d) {
      double mn = 1e300, mx = -1e300;
      for (int k = 0; k < count; ++k) {
        mn = std::min(mn, v[k][d]);
        mx = std::max(mx, v[k][d]);
      }
      mn -= pad;
      mx += pad;
      if (mx < lo_[d] || mn > hi_[d]) return false;
      a[d] = std::clamp(static_cast<int>(std::floor((mn - lo_[d]) / cell_)), 0, dims_[d] - 1);
      b[d] = std::clamp(static_cast<int>(std::floor((mx - lo_[d]) / cell_)), 0, dims_[d] - 1);
    }
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x)
          cells[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x].push_back(id);
    return true;
  };
  const core::Adjacency adj = core::buildAdjacency(mesh);
  for (std::size_t t = 0; t < mesh.numTets(); ++t) {
    std::array<Vec3, 4> v{};
    for (int k = 0; k < 4; ++k) v[k] = mesh.point(mesh.tets[t][k]);
    if (bin(v.data(), 4, 0.0, tetCells_, static_cast<std::uint32_t>(tets_.size()))) {
      tets_.push_back(v);
    }
    for (int f = 0; f < 4; ++f) {
      if (adj.faces[t][f].tet != core::kNoTet) continue;
      std::array<Vec3, 3> tri{};
      int m = 0;
      for (int k = 0; k < 4; ++k)
        if (k != f) tri[m++] = v[k];
      if (bin(tri.data(), 3, reach_, triCells_, static_cast<std::uint32_t>(tris_.size()))) {
        tris_.push_back(tri);
      }
    }
  }
}

bool BoneRegion::cellOf(const Vec3& p, std::size_t& idx) const {
  std::array<int, 3> c{};
  for (int d = 0; d < 3; ++d) {
    const double f = (p[d] - lo_[d]) / cell_;
    if (!(f >= 0) || f >= dims_[d]) return false;
    c[d] = static_cast<int>(f);
  }
  idx = (static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
  return true;
}

bool BoneRegion::inside(const Vec3& p) const {
  std::size_t idx = 0;
  if (!cellOf(p, idx)) return false;
  for (const std::uint32_t t : tetCells_[idx]) {
    const auto& v = tets_[t];
    const double vol = det3(sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
    const double b0 = det3(sub(v[1], p), sub(v[2], p), sub(v[3], p)) / vol;
    const double b1 = det3(sub(p, v[0]), sub(v[2], v[0]), sub(v[3], v[0])) / vol;
    const double b2 = det3(sub(v[1], v[0]), sub(p, v[0]), sub(v[3], v[0])) / vol;
    const double b3 = det3(sub(v[1], v[0]), sub(v[2], v[0]), sub(p, v[0])) / vol;
    if (std::min({b0, b1, b2, b3}) >= 0) return true;
  }
  return false;
}

double BoneRegion::surfaceDistanceAtMostReach(const Vec3& p) const {
  std::size_t idx = 0;
  if (!cellOf(p, idx)) return 0.0;  // outside the region: no claim
  double best = reach_;
  for (const std::uint32_t t : triCells_[idx]) {
    const auto& q = tris_[t];
    best = std::min(best, norm(sub(p, closestPointOnTriangle(p, q[0], q[1], q[2]))));
  }
  return best;
}

double sweptVolumeInBone(const PolylineDistance& dist, double r, const BoneRegion& bone,
                         double hMin) {
  const Vec3 lo = bone.lo(), hi = bone.hi();
  double ext = 0;
  for (int d = 0; d < 3; ++d) ext = std::max(ext, hi[d] - lo[d]);
  return sweptVolumeIn(dist, r, lo, hi, lo, ext, hMin, bone);
}

#ifdef TETDRILL_BENCH_HAS_IO
Case fileCase(const std::string& path, int dMax) {
  Case c;
  c.name = std::filesystem::path(path).stem().string();
  c.mesh = tetdrill::io::readTetMesh(path);
  c.bone = true;
  const auto& m = c.mesh;
  c.lo = m.point(0);
  c.hi = c.lo;
  for (std::size_t i = 0; i < m.numPoints(); ++i) {
    for (int d = 0; d < 3; ++d) {
      c.lo[d] = std::min(c.lo[d], m.point(i)[d]);
      c.hi[d] = std::max(c.hi[d], m.point(i)[d]);
    }
  }
  double edge = 0.0;
  for (const auto& t : m.tets) {
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) edge += norm(sub(m.point(t[i]), m.point(t[j]))) / 6.0;
  }
  edge /= static_cast<double>(m.numTets());
  c.dMax = dMax;
  if (c.dMax < 0) {
    double best = 1e9;
    for (int d = 0; d <= 10; ++d) {
      const double e = edge / std::pow(2.0, d);
      if (std::abs(std::log(e / 0.05)) < best) {
        best = std::abs(std::log(e / 0.05));
        c.dMax = d;
      }
    }
  }
  // Top of the bone: the highest boundary vertex per 1 mm column (x, y).
  const auto adj = tetdrill::core::buildAdjacency(m);
  const double cell = 1.0;
  const int nx = static_cast<int>((c.hi[0] - c.lo[0]) / cell) + 1;
  const int ny = static_cast<int>((c.hi[1] - c.lo[1]) / cell) + 1;
  std::vector<double> top(static_cast<std::size_t>(nx) * ny, -1e300);
  for (std::size_t t = 0; t < m.numTets(); ++t) {
    for (int f = 0; f < 4; ++f) {
      if (adj.faces[t][f].tet != tetdrill::core::kNoTet) continue;
      for (int k = 0; k < 4; ++k) {
        if (k == f) continue;
        const Vec3 q = m.point(m.tets[t][k]);
        const int i = static_cast<int>((q[0] - c.lo[0]) / cell);
        const int j = static_cast<int>((q[1] - c.lo[1]) / cell);
        double& z = top[static_cast<std::size_t>(j) * nx + i];
        z = std::max(z, q[2]);
      }
    }
  }
  const Case* self = &c;
  auto topAt = [self, &top, nx, ny, cell](double x, double y) {
    const int i0 = static_cast<int>((x - self->lo[0]) / cell);
    const int j0 = static_cast<int>((y - self->lo[1]) / cell);
    double z = -1e300;
    for (int j = std::max(0, j0 - 1); j <= std::min(ny - 1, j0 + 1); ++j)
      for (int i = std::max(0, i0 - 1); i <= std::min(nx - 1, i0 + 1); ++i)
        z = std::max(z, top[static_cast<std::size_t>(j) * nx + i]);
    return z;
  };
  const int ax = c.hi[0] - c.lo[0] >= c.hi[1] - c.lo[1] ? 0 : 1;
  Vec3 mid = scale(add(c.lo, c.hi), 0.5);
  const double len = 60.0;
  {
    // The line across (offset in 2 mm steps over the middle half) whose bone top is highest on
    // average (a column without bone counts as the bottom of the box).
    const double span = c.hi[1 - ax] - c.lo[1 - ax];
    double bestScore = -1e300;
    double bestOff = 0.0;
    for (int o = 0; 2.0 * (o / 2) <= 0.25 * span;
         ++o) {  // 0, +2, -2, +4, ...: the centre wins ties
      const double off = (o % 2 ? 2.0 : -2.0) * ((o + 1) / 2);
      double score = 0.0;
      for (int k = 0; k <= 120; ++k) {
        Vec3 q = mid;
        q[ax] += (k / 120.0 - 0.5) * len;
        q[1 - ax] += off;
        const double z = topAt(q[0], q[1]);
        score += z > -1e299 ? z : c.lo[2];
      }
      if (score > bestScore) {
        bestScore = score;
        bestOff = off;
      }
    }
    mid[1 - ax] += bestOff;
  }
  // The top along the path, smoothed over +-1 mm of path so the burr does not jump on a ridge.
  const int n = 601;
  std::vector<double> zs(n);
  double last = c.hi[2];
  for (int k = 0; k < n; ++k) {
    const double u = static_cast<double>(k) / (n - 1);
    Vec3 q = mid;
    q[ax] += (u - 0.5) * len;
    q[1 - ax] += 2.5 * std::sin(2 * std::numbers::pi * 3 * u);
    const double z = topAt(q[0], q[1]);
    zs[static_cast<std::size_t>(k)] = z > -1e299 ? z : last;
    last = zs[static_cast<std::size_t>(k)];
  }
  std::vector<double> smooth(n);
  for (int k = 0; k < n; ++k) {
    double z = -1e300;
    for (int w = std::max(0, k - 10); w <= std::min(n - 1, k + 10); ++w) z = std::max(z, zs[w]);
    smooth[static_cast<std::size_t>(k)] = z;
  }
  c.stroke = sampleStroke([&](double u) {
    Vec3 q = mid;
    q[ax] += (u - 0.5) * len;
    q[1 - ax] += 2.5 * std::sin(2 * std::numbers::pi * 3 * u);
    const double t = u * (n - 1);
    const int k = std::min(n - 2, static_cast<int>(t));
    const double f = t - k;
    q[2] = (1 - f) * smooth[static_cast<std::size_t>(k)] +
           f * smooth[static_cast<std::size_t>(k) + 1] - 0.6 - 0.8 * u;
    return q;
  });
  return c;
}
#endif

}  // namespace tetdrill::bench
