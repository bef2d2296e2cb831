// SPDX-License-Identifier: AGPL-3.0-or-later
// Per-tet CT density, dihedral angles and boundary faces (plain geometry, no third-party code).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "small_linalg.h"
#include "tetdrill/io/bone_mesher.h"

namespace tetdrill::io {

void assignDensity(core::TetMesh& mesh, const CtVolume& ct) {
  mesh.density.assign(mesh.numTets(), 0.f);
  if (ct.numVoxels() == 0) return;
  // Work in continuous index space: the affine map keeps "centre inside tet" unchanged.
  std::vector<linalg::Vec3d> q(mesh.numPoints());
  for (std::uint32_t v = 0; v < mesh.numPoints(); ++v) {
    const core::Vec3 ijk = ct.toIndex(mesh.point(v));
    q[v] = linalg::Vec3d(ijk[0], ijk[1], ijk[2]);
  }
  constexpr double kEps = 1e-9;
  for (std::size_t t = 0; t < mesh.numTets(); ++t) {
    const auto& tet = mesh.tets[t];
    const linalg::Vec3d& q0 = q[tet[0]];
    linalg::Mat3d m;
    m.setCol(0, q[tet[1]] - q0);
    m.setCol(1, q[tet[2]] - q0);
    m.setCol(2, q[tet[3]] - q0);
    linalg::Vec3d lo = q0, hi = q0;
    for (int k = 1; k < 4; ++k) {
      lo = lo.cwiseMin(q[tet[k]]);
      hi = hi.cwiseMax(q[tet[k]]);
    }
    double sum = 0.0;
    std::size_t count = 0;
    const double det = m.determinant();
    if (std::abs(det) > 1e-300) {
      const linalg::Mat3d inv = m.inverse();
      std::array<long long, 3> a{}, b{};
      for (int d = 0; d < 3; ++d) {
        a[d] = std::max(0LL, static_cast<long long>(std::ceil(lo[d] - kEps)));
        b[d] = std::min(static_cast<long long>(ct.size[d]) - 1,
                        static_cast<long long>(std::floor(hi[d] + kEps)));
      }
      for (long long k = a[2]; k <= b[2]; ++k) {
        for (long long j = a[1]; j <= b[1]; ++j) {
          for (long long i = a[0]; i <= b[0]; ++i) {
            const linalg::Vec3d l = inv * (linalg::Vec3d(double(i), double(j), double(k)) - q0);
            if (l[0] >= -kEps && l[1] >= -kEps && l[2] >= -kEps && l.sum() <= 1.0 + kEps) {
              sum += ct.hu[ct.index(std::size_t(i), std::size_t(j), std::size_t(k))];
              ++count;
            }
          }
        }
      }
    }
    if (count > 0) {
      mesh.density[t] = static_cast<float>(sum / double(count));
    } else {
      const linalg::Vec3d c = 0.25 * (q[tet[0]] + q[tet[1]] + q[tet[2]] + q[tet[3]]);
      mesh.density[t] = ct.sampleIndex({c[0], c[1], c[2]});
    }
  }
}

double minDihedralAngleDeg(const core::TetMesh& mesh) {
  double best = 180.0;
  for (const auto& tet : mesh.tets) {
    linalg::Vec3d p[4];
    for (int k = 0; k < 4; ++k) {
      const auto v = mesh.point(tet[k]);
      p[k] = linalg::Vec3d(v[0], v[1], v[2]);
    }
    // Outward unit normal of the face opposite vertex k.
    linalg::Vec3d n[4];
    for (int k = 0; k < 4; ++k) {
      const linalg::Vec3d& a = p[(k + 1) % 4];
      const linalg::Vec3d& b = p[(k + 2) % 4];
      const linalg::Vec3d& c = p[(k + 3) % 4];
      linalg::Vec3d nk = (b - a).cross(c - a);
      if (nk.dot(p[k] - a) > 0) nk = -nk;
      const double len = nk.norm();
      if (len == 0.0) return 0.0;
      n[k] = nk / len;
    }
    for (int f = 0; f < 4; ++f) {
      for (int g = f + 1; g < 4; ++g) {
        const double cosine = std::clamp(-n[f].dot(n[g]), -1.0, 1.0);
        best = std::min(best, std::acos(cosine) * 180.0 / std::numbers::pi);
      }
    }
  }
  return best;
}

core::SurfaceMesh boundarySurface(const core::TetMesh& mesh) {
  struct FaceKeyHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& k) const {
      return (std::size_t(k[0]) * 73856093u) ^ (std::size_t(k[1]) * 19349663u) ^
             (std::size_t(k[2]) * 83492791u);
    }
  };
  std::unordered_map<std::array<std::uint32_t, 3>, std::pair<std::uint32_t, int>, FaceKeyHash>
      faces;
  faces.reserve(mesh.numTets() * 2);
  for (std::uint32_t t = 0; t < mesh.numTets(); ++t) {
    for (int f = 0; f < 4; ++f) {
      std::array<std::uint32_t, 3> key{};
      int n = 0;
      for (int k = 0; k < 4; ++k) {
        if (k != f) key[n++] = mesh.tets[t][k];
      }
      std::sort(key.begin(), key.end());
      auto [it, inserted] = faces.try_emplace(key, t, f);
      if (!inserted) it->second.second = -1;  // interior face
    }
  }
  core::SurfaceMesh s;
  std::vector<std::uint32_t> remap(mesh.numPoints(), core::kNoTet);
  const auto use = [&](std::uint32_t v) {
    if (remap[v] == core::kNoTet) {
      remap[v] = static_cast<std::uint32_t>(s.points.size() / 3);
      const auto p = mesh.point(v);
      s.points.insert(s.points.end(), p.begin(), p.end());
    }
    return remap[v];
  };
  // Deterministic order: by tet, then face.
  std::vector<std::pair<std::uint32_t, int>> boundary;
  for (const auto& [key, tf] : faces) {
    if (tf.second >= 0) boundary.push_back(tf);
  }
  std::sort(boundary.begin(), boundary.end());
  for (const auto& [t, f] : boundary) {
    const auto& tet = mesh.tets[t];
    std::array<std::uint32_t, 3> tri{};
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      if (k != f) tri[n++] = tet[k];
    }
    const auto a = mesh.point(tri[0]), b = mesh.point(tri[1]), c = mesh.point(tri[2]),
               o = mesh.point(tet[f]);
    const linalg::Vec3d ea(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    const linalg::Vec3d eb(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    const linalg::Vec3d eo(o[0] - a[0], o[1] - a[1], o[2] - a[2]);
    if (ea.cross(eb).dot(eo) > 0) std::swap(tri[1], tri[2]);  // normal away from the tet
    s.triangles.push_back({use(tri[0]), use(tri[1]), use(tri[2])});
    s.rootId.push_back(t);
  }
  return s;
}

}  // namespace tetdrill::io
